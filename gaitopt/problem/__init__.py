"""Gait problems: phases, events, constraints and costs by name (transcription-independent).

The names below are imported lazily, so that ``gaitopt.problem.spec`` (a plain value, used by the command
line's parsers) does not pull in CasADi.
"""

__all__ = ["GaitProblem", "Phase", "FLAT", "TOE", "GAITS", "gait_a", "gait_b", "GaitSpec"]


def __getattr__(name):
    if name == "GaitSpec":
        from gaitopt.problem.spec import GaitSpec

        return GaitSpec
    if name in __all__:
        from gaitopt.problem import gait

        return getattr(gait, name)
    raise AttributeError(f"module 'gaitopt.problem' has no attribute {name!r}")
