"""The robot: parameter file, URDF generation, Pinocchio models and the leg relabeling."""
