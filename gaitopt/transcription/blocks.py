"""Names of the NLP blocks that every transcription declares, so that no module spells them itself.

Besides a method's own variables (:mod:`gaitopt.transcription.hermite_simpson`,
:mod:`gaitopt.transcription.spline`), :func:`gaitopt.transcription.nlp.transcribe` declares, for
every method, the impact's unknowns and each phase's cost integrals; these are what one optimum hands
to the next solve (:func:`carry_over`).
"""

from __future__ import annotations

#: the layout blocks of the impact that every transcription shares: the post-impact floating-base
#: velocity V+ (nq + 5, 1: m/s, rad/s) and the impulse on the landing foot (6, 1: N.s, N.m.s)
V_PLUS, IMPULSE = "impact.V_plus", "impact.impulse"
#: their bounds and scales (decision = scaled x scale): |V+| <= 20 m/s (rad/s) entrywise, scale 1; the
#: impulse within m g N.s (N.m.s) entrywise, scale 10
V_PLUS_BOUND, V_PLUS_SCALE, IMPULSE_SCALE = 20.0, 1.0, 10.0
#: the scales of a point's (q, v, a) (rad, rad/s, rad/s^2) and of a phase's duration (s), every method's
Q_SCALE, V_SCALE, A_SCALE, DURATION_SCALE = 1.0, 1.0, 10.0, 0.1


def integral_block(phase: str) -> str:
    """The layout block of a phase's cost integrals (one per cost term, N^2.m^2.s)."""
    return f"{phase}.integral"


def carry_over(values: dict) -> dict:
    """What an optimum hands to the next solve besides its trajectory: the impact's V+ and impulse and
    the cost integrals (the blocks :func:`transcribe` declares for every method)."""
    return {k: v for k, v in values.items() if k in (V_PLUS, IMPULSE) or k.endswith(".integral")}


__all__ = ["V_PLUS", "IMPULSE", "V_PLUS_BOUND", "V_PLUS_SCALE", "IMPULSE_SCALE", "Q_SCALE", "V_SCALE", "A_SCALE",
           "DURATION_SCALE", "integral_block", "carry_over"]
