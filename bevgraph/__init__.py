"""bevgraph: battery-electric-vehicle concept design as an equation graph with units."""
