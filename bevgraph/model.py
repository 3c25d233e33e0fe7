"""Model files and the library API: ``load`` a TOML model under a profile, then evaluate.

A model file is TOML. ``[model]`` holds ``name``, ``description``, ``profile`` and
``outputs`` (the headline nodes of ``bevgraph eval``); ``[sweep]`` holds a design space; every
other table (``[design]``, ``[layout]``, ``[parameters]`` ...) only groups input values, given
as numbers, booleans or strings with units (``"40 kWh"``). A profile file
(``models/profiles/NAME.toml``) holds the profile's parameter values in the same way.
Precedence: input default < profile file < model file < ``set``.
"""
from __future__ import annotations

import hashlib
import tomllib
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path
from typing import Any, Callable, Iterable

from .cache import ResultCache, default_cache_dir
from .errors import ModelFileError
from .graph import Explanation, Graph, Session, closest
from .node import Node

PACKAGE_DIR = Path(__file__).resolve().parent
MODELS_DIR = PACKAGE_DIR / "_models"
if not MODELS_DIR.is_dir():  # editable install / source checkout
    MODELS_DIR = PACKAGE_DIR.parent / "models"
RESERVED_TABLES = ("model", "sweep")


@dataclass
class ModelFile:
    path: Path | None
    name: str
    description: str = ""
    profile: str | None = None
    outputs: list[str] = field(default_factory=list)
    not_checked: list[str] = field(default_factory=list)
    diff_outputs: list[str] = field(default_factory=list)
    values: dict[str, Any] = field(default_factory=dict)
    sweep: dict[str, Any] = field(default_factory=dict)


def read_toml(path: Path) -> dict[str, Any]:
    try:
        with open(path, "rb") as fh:
            return tomllib.load(fh)
    except FileNotFoundError:
        raise ModelFileError(f"model file not found: {path}") from None
    except tomllib.TOMLDecodeError as exc:
        raise ModelFileError(f"{path}: not valid TOML ({exc})") from None
    except OSError as exc:
        raise ModelFileError(f"cannot read {path}: {exc.strerror}") from None


def read_model_file(path: str | Path) -> ModelFile:
    path = Path(path)
    doc = read_toml(path)
    head = doc.get("model", {})
    if not isinstance(head, dict):
        raise ModelFileError(f"{path}: [model] must be a table")
    values: dict[str, Any] = {}
    for table, content in doc.items():
        if table in RESERVED_TABLES:
            continue
        if not isinstance(content, dict):
            raise ModelFileError(f"{path}: top-level key {table!r} must be a [table] of values")
        for key, value in content.items():
            if key in values:
                raise ModelFileError(f"{path}: {key!r} is given twice")
            values[key] = value
    lists = {}
    for key in ("outputs", "diff_outputs", "not_checked"):
        value = head.get(key, [])
        if not (isinstance(value, list) and all(isinstance(o, str) for o in value)):
            raise ModelFileError(f"{path}: [model] {key} must be a list of names")
        lists[key] = value
    return ModelFile(path=path, name=str(head.get("name", path.stem)), description=str(head.get("description", "")),
                     profile=head.get("profile"), values=values, sweep=doc.get("sweep", {}), **lists)


def profile_names() -> list[str]:
    return sorted(p.stem for p in (MODELS_DIR / "profiles").glob("*.toml"))


@lru_cache(maxsize=None)
def read_profile(profile: str) -> ModelFile:
    path = MODELS_DIR / "profiles" / f"{profile}.toml"
    if not path.is_file():
        raise ModelFileError(f"unknown profile {profile!r}{closest(profile, profile_names())}; "
                             f"choose one of {', '.join(profile_names())}")
    return read_model_file(path)


@lru_cache(maxsize=1)
def source_version() -> str:
    """Hash of the package's source: part of every cache key (read once per process)."""
    h = hashlib.sha256()
    for f in sorted(PACKAGE_DIR.rglob("*.py")):
        h.update(f.read_bytes())
    return h.hexdigest()[:16]


class Model:
    """One design under one profile: the library's main object (same verbs as the CLI)."""

    def __init__(self, graph: Graph, spec: ModelFile, session: Session, profile_spec: ModelFile):
        self.graph, self.spec, self.session, self.profile_spec = graph, spec, session, profile_spec

    @property
    def profile(self) -> str:
        return self.graph.profile

    @property
    def name(self) -> str:
        return self.spec.name

    def set(self, values: dict[str, Any] | None = None, origin: str = "--set", **kw: Any) -> "Model":
        """Set inputs (or pin computed nodes): ``m.set(battery_capacity="40 kWh")``."""
        for name, raw in {**(values or {}), **kw}.items():
            self.session.assign(name, raw, origin)
        return self

    def __getitem__(self, name: str) -> Any:
        """A node's value as a pint Quantity (unit-less data and flags as they are)."""
        return self.session.quantity(name)

    def value(self, name: str) -> Any:
        """A node's value as a plain float in its declared unit (``unit(name)``)."""
        return self.session.raw(name)

    def unit(self, name: str) -> str | None:
        return self.graph.nodes[self.graph.resolve(name)].unit

    def node(self, name: str) -> Node:
        return self.graph.nodes[self.graph.resolve(name)]

    def evaluate(self, names: Iterable[str] | None = None) -> dict[str, Any]:
        """Values of ``names`` (default: the headline outputs) as Quantities."""
        return {n: self[n] for n in (self.outputs() if names is None else names)}

    def explain(self, name: str, depth: int | None = None) -> Explanation:
        return self.session.explain(name, depth)

    def order(self, targets: Iterable[str] | None = None) -> list[tuple[str, list[str]]]:
        """Stages ``(subsystem, nodes)`` in the order the models must run (see Graph.stages)."""
        return self.graph.stages(targets)

    def nodes(self) -> list[Node]:
        """Every node of this profile (the CLI's ``nodes``)."""
        return [self.graph.nodes[n] for n in self.graph.names()]

    def check(self) -> tuple[int, int]:
        """Evaluate every node that needs no expensive node (the CLI's ``check``); returns
        (cheap nodes evaluated, expensive nodes not run). Raises on the first bad value."""
        cheap = [n for n in self.graph.names() if not self._is_costly(n)]
        for n in cheap:
            self.value(n)
        return len(cheap), sum(node.expensive for node in self.graph.nodes.values())

    def outputs(self) -> list[str]:
        """The headline outputs, then every requirement check (and margin) of this profile."""
        names = [self.graph.resolve(n) for n in self.spec.outputs if self._present(n)]
        checks = sorted((n for n, node in self.graph.nodes.items() if "check" in node.tags), key=self._is_costly)
        margins = sorted((n for n, node in self.graph.nodes.items() if "margin" in node.tags), key=self._is_costly)
        out: list[str] = []
        for n in [*names, *checks, *margins]:
            if n not in out:
                out.append(n)
        return out

    def not_checked(self) -> list[str]:
        """Requirements this profile does not evaluate (from its profile file)."""
        return list(self.profile_spec.not_checked)

    def _is_costly(self, name: str) -> bool:
        """Whether a node needs an expensive node (cheap checks are listed, and run, first)."""
        nodes = self.graph.nodes
        return nodes[name].expensive or any(nodes[a].expensive for a in self.graph.ancestors(name))

    def _present(self, name: str) -> bool:
        return name in self.graph.nodes or name in self.graph.aliases


def load(path: str | Path | None = None, profile: str | None = None, *,
         nodes: Callable[[], list[Node]] | None = None, cache: bool | ResultCache = True,
         set: dict[str, Any] | None = None, switched: dict[str, str] | None = None) -> Model:
    """Load a model file (default: the final design) under a profile (default: the file's, else corrected).

    ``nodes`` supplies the node definitions (default: the BEV model); ``cache`` may be False
    (memory only), True (``BEVGRAPH_CACHE_DIR`` or the user cache) or a ResultCache;
    ``switched`` makes named nodes use another profile's variant (see Graph).
    """
    if nodes is None:
        from .vehicle import all_nodes as nodes
    if path is None:
        spec = read_model_file(MODELS_DIR / "aue881_final.toml")
        profile = profile or "corrected"
    else:
        spec = read_model_file(path)
    profile = profile or spec.profile or "corrected"
    profile_spec = read_profile(profile)  # validates the profile name
    graph = build_graph(nodes, profile, switched)
    if cache is True:
        store = ResultCache(default_cache_dir())
    elif cache is False:
        store = ResultCache(None)
    else:
        store = cache
    session = Session(graph, store, code_version=source_version())
    model = Model(graph, spec, session, profile_spec)
    where = spec.path.name if spec.path else "model file"
    for origin, values in (("profile " + profile, profile_spec.values), (where, spec.values)):
        for name, raw in values.items():
            if not model._present(name):
                raise ModelFileError(f"{origin}: unknown node {name!r}{closest(name, graph.names())}")
            model.set({name: raw}, origin=origin)
    known = _all_names(nodes)
    for name in [*spec.outputs, *spec.diff_outputs]:  # another profile's node is skipped, a typo is an error
        if name not in known and not model._present(name):
            raise ModelFileError(f"{where}: unknown output {name!r}{closest(name, graph.names())}")
    if set:
        model.set(set)
    return model


@lru_cache(maxsize=None)
def _all_names(nodes: Callable[[], list[Node]]) -> frozenset[str]:
    return frozenset(name for n in nodes() for name in (n.name, *n.aliases))


_GRAPHS: dict[tuple, Graph] = {}


def build_graph(nodes: Callable[[], list[Node]], profile: str, switched: dict[str, str] | None = None) -> Graph:
    """The validated graph of a profile (optionally with switched variants), built once per process."""
    key = (nodes, profile, tuple(sorted((switched or {}).items())))
    if key not in _GRAPHS:
        _GRAPHS[key] = Graph(nodes(), profile, switched)
    return _GRAPHS[key]
