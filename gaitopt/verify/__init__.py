"""Independent verification of a solved gait: every named constraint re-evaluated with numpy and
Pinocchio on a grid finer than the optimiser's mesh (see :mod:`gaitopt.verify.check`)."""

from gaitopt.verify.check import VerificationReport, Violation, fine_grid, verify

__all__ = ["verify", "VerificationReport", "Violation", "fine_grid"]
