"""Elastic event terms: a one-sided event row whose violation the NLP penalises instead of forbidding.

An elastic term (``EventConstraint.elastic`` set) gets a slack block s >= 0 (one per row, in the row's
scaled units): the row becomes lb <= g / scale + s (or g / scale - s <= ub), and the slacks' weighted
sum joins the cost -- an exact penalty when the weight exceeds the row's multiplier, so that the optimum
is the same. The verification checks the term exactly.
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from gaitopt.problem.terms import EventContext, bounds_vector

#: an elastic slack starts this far (scaled units) above what the initial guess violates its row by
ELASTIC_START = 1.0


def elastic_block(term: str) -> str:
    """The layout block of an elastic event term's slacks (one per row, in the term's scaled units)."""
    return f"elastic.{term}"


def declare_elastic(problem, layout) -> list[str]:
    """Declare the slack block of every elastic event term (``term.elastic`` set: a one-sided term whose
    violation is penalised in the cost instead of forbidden, an exact penalty when the weight exceeds
    the term's multiplier); its size from the term evaluated on placeholder symbols."""
    names = []
    d = problem.biped.dims
    for term in problem.events:
        if getattr(term, "elastic", None) is None:
            continue
        lo, hi, _ = bounds_vector(term, 1)
        if np.isfinite(lo).any() == np.isfinite(hi).any():
            raise ValueError(f"elastic event {term.name!r} must be bounded on one side only")
        syms = [ca.MX.sym(n, k) for n, k in (("q", d.nq), ("v", d.nq), ("V", d.nv_float), ("I", 6),
                                             ("q0", d.nq), ("v0", d.nq), ("T", 1))]
        n = ca.vec(term.fn(EventContext(problem.dyn, *syms, speed=1.0))).numel()
        layout.add(elastic_block(term.name), (n, 1), 0.0, np.inf, 0.0, 1.0)
        names.append(term.name)
    return names


def initial_slacks(problem, layout, names, g: np.ndarray) -> None:
    """Set the slacks of the elastic terms ``names`` just large enough that the initial guess satisfies
    their rows (g: the rows without their slacks at the guess, scaled, in ``names``' order), plus
    ELASTIC_START."""
    k = 0
    for name in names:
        term = problem.events[name]
        blk = layout.blocks[elastic_block(name)]
        lo, hi, sc = bounds_vector(term, blk.size)
        gi = g[k:k + blk.size]
        need = np.where(np.isfinite(lo / sc), lo / sc - gi, gi - hi / sc)
        layout.set_initial(elastic_block(name), np.maximum(need, 0.0) + ELASTIC_START)
        k += blk.size


__all__ = ["ELASTIC_START", "elastic_block", "declare_elastic", "initial_slacks"]
