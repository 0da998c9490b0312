"""Independent verification of a solved gait: every named constraint re-evaluated with numpy and
Pinocchio on a grid finer than the optimiser's mesh (see :mod:`gaitopt.verify.check`)."""

from gaitopt.verify.check import fine_grid, verify
from gaitopt.verify.report import Failure, VerificationReport, Violation

__all__ = ["verify", "VerificationReport", "Violation", "Failure", "fine_grid"]
