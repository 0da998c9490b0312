"""Transcription methods by specification: one frozen value that rebuilds a method exactly.

A :class:`MethodSpec` names a strategy of :data:`METHODS` and its discretisation: for ``dt`` (Hermite-
Simpson direct transcription) the intervals per phase, the grading of the phase ends, or an explicit
:class:`~gaitopt.transcription.mesh.Mesh`; for ``spline`` (the paper's parameterisation) the grid
intervals M and the toe subphase's form. ``spec.build()`` gives the method; every method's ``spec``
gives back its spec, so an outcome, a result file, the cache of NLPs and the sensitivity analysis all
rebuild the same method::

    MethodSpec("dt", nodes=20, grade=2).build()        # HermiteSimpson
    MethodSpec("dt", nodes={"flat": 16, "toe": 6})     # intervals per phase
    MethodSpec("spline", nodes=10).build()             # PaperSpline
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping

from gaitopt.errors import InputError
from gaitopt.transcription.mesh import MAX_GRADE, MAX_INTERVALS, Mesh


@dataclass(frozen=True)
class MethodSpec:
    """name: "dt" or "spline"; nodes: intervals per phase (an int for all, or (phase, int) pairs; the
    spline's grid intervals M); grade: dt's end grading (0 uniform); mesh: dt's explicit mesh (then
    nodes and grade are ignored); toe: the spline's toe subphase ("time-law" or "time-cubic")."""

    name: str = "dt"
    nodes: int | tuple[tuple[str, int], ...] = 20
    grade: int = 0
    mesh: Mesh | None = None
    toe: str = "time-law"

    def __post_init__(self):
        if self.name not in METHOD_NAMES:
            raise InputError(f"unknown method {self.name!r} (expected one of {', '.join(METHOD_NAMES)})")
        n = self.nodes
        if isinstance(n, Mapping):
            object.__setattr__(self, "nodes", tuple((str(k), v) for k, v in n.items()))
        for v in ([n] if not isinstance(self.nodes, tuple) else [v for _, v in self.nodes]):
            if isinstance(v, bool) or not isinstance(v, int) or not 1 <= v <= MAX_INTERVALS:
                raise InputError(f"nodes must be an integer 1 to {MAX_INTERVALS}, got {v!r}")
        if isinstance(self.grade, bool) or not isinstance(self.grade, int) or not 0 <= self.grade <= MAX_GRADE:
            raise InputError(f"grade must be an integer 0 to {MAX_GRADE}, got {self.grade!r}")
        if self.name == "spline" and (self.mesh is not None or self.grade or isinstance(self.nodes, tuple)):
            raise InputError("the spline method takes one grid size (nodes), no mesh or grade")

    def intervals(self) -> int | dict[str, int]:
        """``nodes`` as an int or a phase -> intervals mapping."""
        return dict(self.nodes) if isinstance(self.nodes, tuple) else self.nodes

    def build(self):
        """The method instance."""
        from gaitopt.transcription.hermite_simpson import HermiteSimpson
        from gaitopt.transcription.spline import PaperSpline

        if self.name == "dt":
            return HermiteSimpson(self.intervals(), self.grade, self.mesh)
        return PaperSpline(self.nodes, self.toe)

    def coarsest(self) -> int:
        """The fewest intervals of any phase (for messages and the result's ``nodes``)."""
        if self.mesh is not None:
            return min(len(f) for _, f in self.mesh.phases)
        return min(v for _, v in self.nodes) if isinstance(self.nodes, tuple) else int(self.nodes)

    def describe(self) -> str:
        if self.mesh is not None:
            return f"{self.name} ({self.mesh.describe()})"
        n = ", ".join(f"{k} {v}" for k, v in self.nodes) if isinstance(self.nodes, tuple) else f"N = {self.nodes}"
        return f"{self.name} ({n}{f', grade {self.grade}' if self.grade else ''})"

    def to_dict(self) -> dict:
        d = {"name": self.name, "nodes": self.intervals(), "grade": self.grade}
        if self.mesh is not None:
            d["mesh"] = self.mesh.to_dict()
        if self.name == "spline":
            d["toe"] = self.toe
        return d

    @classmethod
    def from_dict(cls, d, where: str = "method") -> "MethodSpec":
        if not isinstance(d, dict):
            raise InputError(f"{where} must be an object")
        extra = sorted(set(d) - {"name", "nodes", "grade", "mesh", "toe"})
        if extra:
            raise InputError(f"{where}: unknown key(s) {', '.join(map(str, extra))}")
        mesh = Mesh.from_dict(d["mesh"], f"{where}.mesh") if d.get("mesh") is not None else None
        try:
            return cls(d.get("name", "dt"), d.get("nodes", 20), d.get("grade", 0), mesh, d.get("toe", "time-law"))
        except (InputError, TypeError) as e:
            raise InputError(f"{where}: {e}") from None


METHOD_NAMES = ("dt", "spline")

__all__ = ["MethodSpec", "METHOD_NAMES"]
