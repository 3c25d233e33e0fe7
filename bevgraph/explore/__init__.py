"""Design-space exploration: sweeps, frame-rail sizing, optimiser, plots (drivers and recorders)."""
