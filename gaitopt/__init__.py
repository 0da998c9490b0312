"""gaitopt: energy-optimal cyclic walking gaits for a 3-D biped.

Trajectory optimisation with CasADi + Ipopt over a Pinocchio model of the
robot.  Importing this package is deliberately cheap: heavy dependencies
(casadi, pinocchio) are imported only by the submodules that need them.
"""

__version__ = "0.1.0"
