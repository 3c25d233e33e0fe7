import pytest


@pytest.fixture(autouse=True)
def isolated_cache(tmp_path_factory, monkeypatch):
    """Every test session uses its own disk cache, never the user's."""
    monkeypatch.setenv("BEVGRAPH_CACHE_DIR", str(tmp_path_factory.getbasetemp() / "cache"))
