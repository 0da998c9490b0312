"""Gait problems: phases, events, constraints and costs by name (transcription-independent)."""

from gaitopt.problem.gait import FLAT, GAITS, TOE, GaitProblem, Phase, gait_a, gait_b

__all__ = ["GaitProblem", "Phase", "FLAT", "TOE", "GAITS", "gait_a", "gait_b"]
