"""Pure numeric solvers (beam, longitudinal and lateral simulations): no graph, no units."""
