"""bevgraph: battery-electric-vehicle concept design as an equation graph with units.

    import bevgraph
    m = bevgraph.load("models/aue881_final.toml", profile="legacy")
    m.set(battery_capacity="40 kWh")
    m["profit"]            # a pint Quantity
    m.explain("profit")    # the dependency tree as data
"""
from .errors import BevgraphError
from .model import Model, load
from .node import Input, node
from .units import Quantity, ureg

__all__ = ["load", "Model", "node", "Input", "Quantity", "ureg", "BevgraphError"]
