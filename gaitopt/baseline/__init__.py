"""Baselines to measure gaitopt against (not used by ``gaitopt solve``)."""
