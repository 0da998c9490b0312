"""Analysis of optima: robot variants (parameter files with changed values) and the sensitivity of the
optimal cost to the robot's parameters (envelope theorem)."""
