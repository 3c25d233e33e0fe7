"""The engine: an equation graph of unit-carrying nodes; it knows no particular model."""
