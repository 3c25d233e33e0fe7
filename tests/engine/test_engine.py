"""The engine on small graphs of its own: laziness, invalidation, units, errors, aliases, variants, cache."""
from __future__ import annotations

import math
import types

import pytest
from hypothesis import given, strategies as st

from bevgraph.engine.cache import ResultCache, cache_key
from bevgraph.engine.errors import GraphError, InputError, NodeEvaluationError, UnitError, UnknownNodeError
from bevgraph.engine.graph import Graph
from bevgraph.engine.session import Session
from bevgraph.engine.node import Input, collect, node
from bevgraph.engine.units import conversion_factor, parse_quantity

CALLS: list[str] = []


def make_module():
    """A toy model: battery energy -> mass -> a slow 'simulation' -> range."""
    mod = types.ModuleType("toy")
    mod.INPUTS = [
        Input("capacity", "kWh", 40.0, "battery energy", aliases=("E_bat",), bounds=(1, 500)),
        Input("density", "Wh/kg", 250.0, "specific energy"),
        Input("layout", None, "RWD", "layout", choices=("FWD", "RWD")),
        Input("other", "kg", 10.0, "unrelated"),
    ]

    @node("kg", inputs={"capacity": "Wh", "density": "Wh/kg"}, eq="E / e")
    def battery_mass(capacity, density):
        """Battery mass."""
        CALLS.append("battery_mass")
        return capacity / density

    @node("kg", inputs={"other": "kg"})
    def other_mass(other):
        CALLS.append("other_mass")
        return other * 2

    @node("km", name="reach", profile="legacy", inputs={"battery_mass": "kg"}, expensive=True)
    def reach_legacy(battery_mass, layout):
        """Legacy reach."""
        CALLS.append("reach_legacy")
        return battery_mass * (1.0 if layout == "RWD" else 0.5)

    @node("km", name="reach", profile="corrected", inputs={"battery_mass": "kg"}, expensive=True)
    def reach_corrected(battery_mass, layout):
        CALLS.append("reach_corrected")
        return battery_mass * 2.0

    @node(None, inputs={"reach": "m"}, tags=("check",))
    def reach_ok(reach):
        return reach > 100_000

    for fn in (battery_mass, other_mass, reach_legacy, reach_corrected, reach_ok):
        fn.__module__ = "toy"
        setattr(mod, fn.__name__, fn)
    return mod


@pytest.fixture
def toy():
    CALLS.clear()
    return collect(make_module())


def test_plain_functions_stay_callable(toy):
    fn = next(n.func for n in toy if n.name == "battery_mass")
    assert fn(40000.0, 250.0) == 160.0


def test_lazy_evaluation_computes_only_ancestors(toy):
    s = Session(Graph(toy, "legacy"))
    assert s.raw("battery_mass") == pytest.approx(160.0)  # 40 kWh converted to Wh at the edge
    assert CALLS == ["battery_mass"]
    assert s.raw("reach") == pytest.approx(160.0)
    assert CALLS == ["battery_mass", "reach_legacy"]
    s.raw("reach")
    assert CALLS == ["battery_mass", "reach_legacy"]  # memoised


def test_set_invalidates_only_descendants(toy):
    s = Session(Graph(toy, "legacy"))
    s.raw("reach"), s.raw("other_mass")
    CALLS.clear()
    s.assign("other", "3 kg", "--set")
    s.raw("reach"), s.raw("other_mass")
    assert CALLS == ["other_mass"]
    s.assign("capacity", "50000 Wh", "--set")
    assert s.raw("reach") == pytest.approx(200.0)
    assert CALLS == ["other_mass", "battery_mass", "reach_legacy"]


def test_edge_conversion_and_quantity(toy):
    s = Session(Graph(toy, "legacy"))
    assert s.raw("reach_ok") is True  # 160 km given as 160000 m
    q = s.quantity("reach")
    assert q.to("m").magnitude == pytest.approx(160000.0)


def test_aliases_work_everywhere(toy):
    g = Graph(toy, "legacy")
    s = Session(g)
    s.assign("E_bat", "20 kWh", "--set")
    assert s.raw("capacity") == 20.0
    assert s.raw("E_bat") == 20.0
    assert g.resolve("E_bat") == "capacity"


def test_variants_follow_the_profile(toy):
    legacy, corrected = Session(Graph(toy, "legacy")), Session(Graph(toy, "corrected"))
    assert legacy.raw("reach") == pytest.approx(160.0)
    assert corrected.raw("reach") == pytest.approx(320.0)
    assert corrected.explain("reach").variant == "reach_corrected [corrected]"


def test_unknown_node_suggests_closest(toy):
    s = Session(Graph(toy, "legacy"))
    with pytest.raises(UnknownNodeError, match="did you mean 'battery_mass'"):
        s.raw("battery_mas")


def test_wrong_units_and_ranges(toy):
    s = Session(Graph(toy, "legacy"))
    with pytest.raises(UnitError, match="kg.*not convertible to kWh"):
        s.assign("capacity", "40kg", "--set")
    for bad in ("nan", "inf", float("nan"), float("-inf")):  # one class for every non-finite value
        with pytest.raises(InputError, match="not a finite value"):
            s.assign("capacity", bad, "--set")
    for bad in ("40 5kWh", "30 kWh 2", "40 kWh/100km", "40*kWh"):  # a value is one number and one unit
        with pytest.raises(UnitError, match="one number and"):
            s.assign("capacity", bad, "--set")
    with pytest.raises(InputError, match="out of range"):
        s.assign("capacity", "0.5 kWh", "--set")
    with pytest.raises(InputError, match="not one of FWD, RWD"):
        s.assign("layout", "AWD", "--set")
    s.assign("layout", "fwd", "--set")
    assert s.raw("layout") == "FWD"


def _module_with(*fns, inputs=()):
    mod = types.ModuleType("bad")
    mod.INPUTS = list(inputs)
    for fn in fns:
        fn.__module__ = "bad"
        setattr(mod, fn.__name__, fn)
    return collect(mod)


def test_cycle_is_reported_with_its_path():
    @node("m", inputs={"b": "m"})
    def a(b):
        return b

    @node("m", inputs={"a": "m"})
    def b(a):
        return a

    with pytest.raises(GraphError, match=r"cycle: (a -> b -> a|b -> a -> b)"):
        Graph(_module_with(a, b), "legacy")


def test_unknown_dependency_is_named():
    @node("m", inputs={"lenght": "m"})
    def area(lenght):
        return lenght

    with pytest.raises(GraphError, match=r"'area' depends on unknown 'lenght' \(did you mean 'length'\?\)"):
        Graph(_module_with(area, inputs=[Input("length", "m", 1.0)]), "legacy")


def test_edge_units_are_checked_at_build():
    @node("m", inputs={"mass": "m"})
    def wrong(mass):
        return mass

    with pytest.raises(GraphError, match="mass is in kg, wrong wants m"):
        Graph(_module_with(wrong, inputs=[Input("mass", "kg", 1.0)]), "legacy")

    @node("m")
    def undeclared(mass):
        return mass

    with pytest.raises(GraphError, match="without declaring the unit"):
        Graph(_module_with(undeclared, inputs=[Input("mass", "kg", 1.0)]), "legacy")


def test_failing_node_is_named():
    @node("m", inputs={"x": "m"})
    def boom(x):
        return 1 / 0

    s = Session(Graph(_module_with(boom, inputs=[Input("x", "m", 1.0)]), "legacy"))
    with pytest.raises(NodeEvaluationError, match="boom: ZeroDivisionError"):
        s.raw("boom")


def test_stages_put_dependencies_first(toy):
    stages = Graph(toy, "legacy").generations(["reach_ok"])
    flat = {n: i for i, stage in enumerate(stages) for n in stage}
    assert flat["capacity"] < flat["battery_mass"] < flat["reach"] < flat["reach_ok"]
    assert "other_mass" not in flat


def test_explain_shows_shared_subtrees_once():
    @node("m", inputs={"x": "m"})
    def y(x):
        return 2 * x

    @node("m", inputs={"x": "m", "y": "m"})
    def z(x, y):
        return x + y

    @node("m", inputs={"y": "m", "z": "m"})
    def top(y, z):
        return y + z

    s = Session(Graph(_module_with(y, z, top, inputs=[Input("x", "m", 1.0)]), "legacy"))
    tree = s.explain("top")
    assert tree.value == 5.0 and [c.name for c in tree.children] == ["y", "z"]
    y_again = tree.children[1].children[1]
    assert y_again.name == "y" and y_again.repeated and not y_again.children
    assert s.explain("top", depth=1).children[0].truncated


# -- cache

def test_cache_hit_miss_and_si_normalisation(toy, tmp_path):
    g = Graph(toy, "legacy")
    s1 = Session(g, ResultCache(tmp_path))
    s1.raw("reach")
    assert CALLS.count("reach_legacy") == 1
    s2 = Session(g, ResultCache(tmp_path))  # a new process: disk hit
    s2.assign("capacity", "40000 Wh", "--set")
    s2.raw("reach")
    assert CALLS.count("reach_legacy") == 1
    assert s2.origin("reach") == "cache"
    s2.assign("capacity", "41 kWh", "--set")
    s2.raw("reach")
    assert CALLS.count("reach_legacy") == 2


def test_cache_key_depends_on_profile_and_version():
    base = cache_key("reach", "1", "legacy", {"m": 1.0})
    assert base != cache_key("reach", "2", "legacy", {"m": 1.0})
    assert base != cache_key("reach", "1", "corrected", {"m": 1.0})
    assert base == cache_key("reach", "1", "legacy", {"m": 1.0 + 0.0})


def test_corrupt_cache_entry_is_recomputed(toy, tmp_path):
    g = Graph(toy, "legacy")
    Session(g, ResultCache(tmp_path)).raw("reach")
    entries = list(tmp_path.rglob("*.npz"))
    assert len(entries) == 1
    entries[0].write_bytes(b"not an entry")
    s = Session(g, ResultCache(tmp_path))
    assert s.raw("reach") == pytest.approx(160.0)
    assert s.origin("reach") == "computed"
    assert ResultCache(tmp_path).get(entries[0].stem) == (True, pytest.approx(160.0))  # rewritten whole


# -- units

@given(st.floats(min_value=1e-6, max_value=1e9, allow_nan=False),
       st.sampled_from([("kWh", "Wh"), ("km/h", "m/s"), ("MPa", "Pa"), ("mm", "m"), ("deg", "rad"), ("N*m", "kJ")]))
def test_unit_round_trip(value, pair):
    a, b = pair
    forth = parse_quantity(f"{value!r} {a}", b)
    back = forth * conversion_factor(b, a)
    assert math.isclose(back, value, rel_tol=1e-12)


@given(st.floats(min_value=-1e6, max_value=1e6, allow_nan=False))
def test_bare_numbers_are_in_the_declared_unit(value):
    assert parse_quantity(repr(value), "kWh") == value
    assert parse_quantity(value, "kWh") == value


def test_spellings_of_a_quantity():
    assert parse_quantity("40kWh", "kWh") == parse_quantity("40 kWh", "kWh") == parse_quantity("40000 Wh", "kWh") == 40.0
    with pytest.raises(UnitError):
        parse_quantity("forty", "kWh")


def test_disk_cache_stays_within_its_budget(tmp_path):
    import numpy as np
    cache = ResultCache(tmp_path, max_bytes=200_000)
    for i in range(20):
        cache.put(f"{i:064x}", np.full(5000, float(i)))  # ~40 kB each
    total = sum(p.stat().st_size for p in tmp_path.rglob("*.npz"))
    assert total <= 200_000 + 45_000  # pruned back under the budget (checked every tenth of it)
    hit, value = ResultCache(tmp_path).get(f"{19:064x}")  # the newest survive
    assert hit and value[0] == 19.0
