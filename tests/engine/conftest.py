"""Fixtures of the engine's tests."""
from __future__ import annotations

import pytest
from toy_model import CALLS, make_module

from bevgraph.engine.node import collect


@pytest.fixture
def toy():
    CALLS.clear()
    return collect(make_module())
