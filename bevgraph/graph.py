"""The equation graph: variant selection, validation, lazy memoised evaluation, explain.

``Graph`` is immutable and validated once per profile: dependencies exist, there is no
cycle, and every edge's units fit (the conversion factor is computed here, once). ``Session``
holds one design's values and evaluates on demand: asking for a node computes only its
ancestors; ``set`` forgets only the descendants of what changed.
"""
from __future__ import annotations

import difflib
import time
from dataclasses import dataclass, field
from functools import lru_cache
from typing import Any, Iterable

import networkx as nx
import numpy as np

from .cache import ResultCache, cache_key
from .errors import BevgraphError, GraphError, InputError, NodeEvaluationError, UnitError, UnknownNodeError
from .node import Node
from .units import Quantity, conversion_factor, fmt_unit, parse_quantity, parse_unit, same_dimension, to_si


def closest(name: str, candidates: Iterable[str]) -> str:
    """' (did you mean X?)' or '' — used by every unknown-name message."""
    match = difflib.get_close_matches(name, list(candidates), n=1, cutoff=0.6)
    return f" (did you mean {match[0]!r}?)" if match else ""


class Graph:
    """The nodes of one profile, as a validated networkx DiGraph (edge: dependency -> user)."""

    def __init__(self, nodes: Iterable[Node], profile: str, switched: dict[str, str] | None = None):
        """``switched`` maps node names to another profile whose variant they use (for diffs
        that move one correction at a time); the label ``profile`` then names the mix."""
        nodes = list(nodes)
        self.switched = dict(switched or {})
        self.base_profile = profile
        self.profile = profile + "".join(f"+{n}={p}" for n, p in sorted(self.switched.items()))
        self.nodes: dict[str, Node] = self._select_variants(nodes, profile, self.switched)
        self.aliases: dict[str, str] = {}
        for n in self.nodes.values():
            for a in n.aliases:
                if a in self.nodes or self.aliases.get(a, n.name) != n.name:
                    raise GraphError(f"alias {a!r} of {n.name!r} is already a node or another node's alias")
                self.aliases[a] = n.name
        self.dag = nx.DiGraph()
        self.dag.add_nodes_from(self.nodes)
        for n in self.nodes.values():
            for dep in n.deps:
                target = self.aliases.get(dep, dep)
                if target not in self.nodes:
                    raise GraphError(f"node {n.name!r} depends on unknown {dep!r}{closest(dep, self.names())}")
                self.dag.add_edge(target, n.name)
        try:
            cycle = nx.find_cycle(self.dag)
        except nx.NetworkXNoCycle:
            cycle = None
        if cycle:
            path = " -> ".join([u for u, _ in cycle] + [cycle[0][0]])
            raise GraphError(f"the graph has a cycle: {path}")
        # plan[name] = ((dependency, factor or None), ...): the conversions at each edge
        self.plan: dict[str, tuple[tuple[str, float | None], ...]] = {
            n.name: tuple(self._edge(n, dep) for dep in n.deps) for n in self.nodes.values() if not n.is_input}
        # cache keys of expensive nodes see their inputs in SI: factor per dependency (None: as is)
        self.si_factors: dict[str, tuple[float | None, ...]] = {
            n.name: tuple(self._si_factor(n, dep) for dep in n.deps) for n in self.nodes.values() if n.expensive}

    @staticmethod
    def _select_variants(nodes: list[Node], profile: str, switched: dict[str, str]) -> dict[str, Node]:
        chosen: dict[str, Node] = {}
        for n in nodes:
            if n.profile not in (None, switched.get(n.name, profile)):
                continue
            prev = chosen.get(n.name)
            if prev is not None:
                if prev.profile == n.profile:
                    raise GraphError(f"node {n.name!r} is defined twice ({prev.variant} and {n.variant})")
                if n.profile is None:  # a profile-specific variant wins over the common one
                    continue
            chosen[n.name] = n
        # a switched variant may need nodes only its own profile has: bring them in too
        by_name = {(n.name, n.profile): n for n in nodes}
        missing = [d for n in chosen.values() if n.name in switched for d in n.deps]
        while missing:
            dep = missing.pop()
            if dep in chosen:
                continue
            extra = next((by_name[(dep, p)] for p in set(switched.values()) if (dep, p) in by_name), None)
            if extra is not None:
                chosen[dep] = extra
                missing.extend(extra.deps)
        return chosen

    def _edge(self, user: Node, dep: str) -> tuple[str, float | None]:
        producer = self.nodes[self.aliases.get(dep, dep)]
        wanted = user.input_units.get(dep)
        where = f"{producer.name} -> {user.name}"
        if wanted is None:
            if producer.unit is None:
                return producer.name, None
            if parse_unit(producer.unit).dimensionless:
                return producer.name, conversion_factor(producer.unit, "")
            raise GraphError(f"edge {where}: {user.name} takes {producer.name} ({fmt_unit(producer.unit)}) "
                             f"without declaring the unit it wants")
        if producer.unit is None:
            raise GraphError(f"edge {where}: {user.name} wants {fmt_unit(wanted) or 'a number'} "
                             f"but {producer.name} carries no unit")
        if not same_dimension(producer.unit, wanted):
            raise GraphError(f"edge {where}: {producer.name} is in {fmt_unit(producer.unit) or 'dimensionless'}, "
                             f"{user.name} wants {fmt_unit(wanted) or 'dimensionless'}")
        return producer.name, conversion_factor(producer.unit, wanted)

    def _si_factor(self, user: Node, dep: str) -> float | None:
        unit = user.input_units.get(dep) or self.nodes[self.aliases.get(dep, dep)].unit
        return None if unit is None else to_si(1.0, unit)

    def names(self) -> list[str]:
        return sorted(self.nodes)

    def resolve(self, name: str) -> str:
        """Canonical node name of a name or alias; UnknownNodeError with a suggestion."""
        if name in self.nodes:
            return name
        if name in self.aliases:
            return self.aliases[name]
        raise UnknownNodeError(f"unknown node {name!r}{closest(name, [*self.nodes, *self.aliases])}")

    @lru_cache(maxsize=None)
    def descendants(self, name: str) -> frozenset[str]:
        return frozenset(nx.descendants(self.dag, name))

    @lru_cache(maxsize=None)
    def ancestors(self, name: str) -> frozenset[str]:
        return frozenset(nx.ancestors(self.dag, name))

    def _subgraph(self, targets: Iterable[str] | None) -> nx.DiGraph:
        if targets is None:
            return self.dag
        keep: set[str] = set()
        for t in targets:
            t = self.resolve(t)
            keep |= self.ancestors(t) | {t}
        return self.dag.subgraph(keep)

    def generations(self, targets: Iterable[str] | None = None) -> list[list[str]]:
        """Topological generations: each node as early as its dependencies allow."""
        return [sorted(stage) for stage in nx.topological_generations(self._subgraph(targets))]

    def stages(self, targets: Iterable[str] | None = None) -> list[tuple[str, list[str]]]:
        """The order the subsystem models run in: ``(group, nodes)`` stages.

        A topological order that prefers subsystems in the order they were defined (mass,
        frame rail, CG, cost ...), cut into runs of one subsystem; every stage needs only
        earlier stages, and within a stage the nodes are in dependency order.
        """
        rank: dict[str, int] = {}
        for n in self.nodes.values():
            rank.setdefault(n.group, len(rank))
        dag = self._subgraph(targets)
        order = nx.lexicographical_topological_sort(dag, key=lambda n: (rank[self.nodes[n].group], n))
        out: list[tuple[str, list[str]]] = []
        for n in order:
            group = self.nodes[n].group
            if not out or out[-1][0] != group:
                out.append((group, []))
            out[-1][1].append(n)
        return out


@dataclass
class Explanation:
    """One node of an explain tree (the CLI renders it; the API returns it)."""

    name: str
    value: Any
    unit: str | None
    origin: str
    description: str
    equation: str
    variant: str
    seconds: float
    children: list["Explanation"] = field(default_factory=list)
    repeated: bool = False   # shown earlier in the tree; children omitted
    truncated: bool = False  # --depth reached; children omitted


def as_quantity(value: Any, unit: str | None) -> Any:
    """A pint Quantity for numeric values with a unit; everything else as it is."""
    if unit is None or isinstance(value, (bool, np.bool_, str)):
        return value
    if isinstance(value, (int, float, np.floating, np.integer, np.ndarray)):
        return Quantity(value, parse_unit(unit))
    return value


class Session:
    """Values of one design on one graph: lazy, memoised, invalidated by ``set``."""

    def __init__(self, graph: Graph, cache: ResultCache | None = None, code_version: str = ""):
        self.graph = graph
        self.cache = cache
        self.code_version = code_version
        self._given: dict[str, tuple[Any, str]] = {}   # name -> (value, origin)
        self._memo: dict[str, Any] = {}
        self._origin: dict[str, str] = {}
        self._seconds: dict[str, float] = {}

    # -- values in
    def assign(self, name: str, raw: Any, origin: str) -> None:
        """Give a node a value (parsed and validated); forget what depended on it."""
        canonical = self.graph.resolve(name)
        node = self.graph.nodes[canonical]
        if node.is_input:
            value = node.parse(raw)
        elif node.unit is not None and not isinstance(raw, (bool, np.bool_)):
            value = self._pin(node, raw)
        elif isinstance(raw, str) and raw.strip().lower() in ("true", "false"):  # a pinned check
            value = raw.strip().lower() == "true"
        else:
            value = raw
        self._given[canonical] = (value, origin)
        self._forget(canonical)

    @staticmethod
    def _pin(node: Node, raw: Any) -> float:
        """A computed node set by hand (its ancestors are then not evaluated)."""
        try:
            value = parse_quantity(raw, node.unit)
        except UnitError as exc:
            raise UnitError(f"{node.name}: {exc}") from None
        return node.check_range(value)

    def _forget(self, name: str) -> None:
        for n in (name, *self.graph.descendants(name)):
            self._memo.pop(n, None)
            self._origin.pop(n, None)
            self._seconds.pop(n, None)

    # -- values out
    def raw(self, name: str) -> Any:
        """The value in the node's own unit, as a plain float / array / object."""
        return self._value(self.graph.resolve(name))

    def quantity(self, name: str) -> Any:
        canonical = self.graph.resolve(name)
        return as_quantity(self._value(canonical), self.graph.nodes[canonical].unit)

    def origin(self, name: str) -> str:
        canonical = self.graph.resolve(name)
        self._value(canonical)
        return self._origin[canonical]

    def _value(self, name: str) -> Any:
        memo = self._memo
        try:
            return memo[name]
        except KeyError:
            pass
        stack = [name]  # depth-first, without recursion: graphs may be thousands of nodes deep
        while stack:
            n = stack[-1]
            if n in memo:
                stack.pop()
                continue
            node = self.graph.nodes[n]
            seconds = 0.0
            if n in self._given:
                value, origin = self._given[n]
            elif node.is_input:
                if node.default is None:
                    raise InputError(f"input {n!r} has no value: set it in the model file or with --set {n}=...")
                value, origin = node.default, "default"
            else:
                plan = self.graph.plan[n]
                missing = [d for d, _ in plan if d not in memo]
                if missing:
                    stack.extend(missing)
                    continue
                args = [memo[d] if f is None or f == 1.0 else memo[d] * f for d, f in plan]
                started = time.perf_counter()
                value, origin = self._compute(node, args)
                seconds = time.perf_counter() - started  # this node's own time, dependencies excluded
            memo[n] = value
            self._origin[n] = origin
            self._seconds[n] = seconds
            stack.pop()
        return memo[name]

    def _compute(self, node: Node, args: list[Any]) -> tuple[Any, str]:
        key = None
        if node.expensive and self.cache is not None:
            si = [a if f is None or isinstance(a, (bool, np.bool_)) else a * f
                  for a, f in zip(args, self.graph.si_factors[node.name])]
            # the variant is part of the key: a diff's mixed graph may run another profile's variant
            key = cache_key(node.name, f"{node.version}:{node.variant}:{self.code_version}",
                            self.graph.base_profile, dict(zip(node.deps, si)))
            hit, value = self.cache.get(key)
            if hit:
                return value, "cache"
        try:
            value = node.func(*args)
        except BevgraphError as exc:
            raise type(exc)(f"{node.name}: {exc}") from None
        except Exception as exc:  # a physics function failed: name the node, hide the traceback
            raise NodeEvaluationError(f"{node.name}: {type(exc).__name__}: {exc}") from None
        if key is not None:
            self.cache.put(key, value)
        return value, "computed"

    # -- explain
    def explain(self, name: str, depth: int | None = None) -> Explanation:
        seen: set[str] = set()

        def build(n: str, level: int) -> Explanation:
            node = self.graph.nodes[n]
            value = self._value(n)
            item = Explanation(name=n, value=value, unit=node.unit, origin=self._origin[n],
                               description=node.description, equation=node.equation,
                               variant=node.variant, seconds=self._seconds.get(n, 0.0))
            deps = [] if n in self._given else [d for d, _ in self.graph.plan.get(n, ())]
            if n in seen and deps:
                item.repeated = True
            elif deps and depth is not None and level >= depth:
                item.truncated = True
            else:
                seen.add(n)
                item.children = [build(d, level + 1) for d in deps]
            return item

        return build(self.graph.resolve(name), 0)
