"""The mesh of a transcription as data: each phase's intervals, as fractions of its duration.

A :class:`Mesh` is what a direct transcription needs to place its points and what a re-solve needs
to reproduce them: per phase, the interval lengths f_k (k = 0..N-1) as fractions of the phase's
duration T_p (sum 1), so that interval k spans [T_p (f_0 + ... + f_{k-1}), T_p (f_0 + ... + f_k)] s.
It is stored in the result file, refined where the verification fails (:meth:`split`), and keys the
cache of transcribed NLPs. Built from a number of intervals per phase, optionally graded at the phase
ends (:func:`graded_fractions`)::

    mesh = Mesh.uniform(("flat", "toe"), {"flat": 16, "toe": 6}, grade=1)
    mesh.intervals("toe")                      # 6
    finer = mesh.split("flat", [0, 1])         # the first two flat intervals halved
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Iterable, Mapping

import numpy as np

from gaitopt.errors import InputError

#: the finest grading offered: end intervals 2^-4 of the others
MAX_GRADE = 4
#: the most intervals a phase may have: 10x the default mesh (the NLP of gait A took 5.2 s and 330 MB to
#: build at N = 200; N = 40 changes the cost by only 1.4 % from N = 20)
MAX_INTERVALS = 200
#: the shortest interval a refinement may create, as a fraction of its phase
MIN_FRACTION = 1e-4


def graded_fractions(n_intervals: int, grade: int = 0) -> np.ndarray:
    """Interval lengths (n,) as fractions of a phase, shortened at both its ends: proportional to
    2^-grade, 2^-(grade-1), ..., 1/2, 1, ..., 1, 1/2, ..., 2^-grade (``grade`` = 0: a uniform mesh).
    A phase starts with a jump (the impact's velocity, the toe's release at heel-off) after which the
    motion changes fastest, and ends where the next jump is prepared; the constraints imposed only at
    the points were broken between the points there (gait A at 1.6 m/s, N = 10: the lateral ZMP
    outside the sole 5 ms after the impact; with the first intervals graded, the heel-side ZMP 23 ms
    before the impact)."""
    N, g = int(n_intervals), int(grade)
    if g < 0:
        raise ValueError(f"grade must be >= 0, got {grade!r}")
    i = np.arange(N)
    lengths = np.minimum(1.0, 2.0 ** (np.minimum(i, N - 1 - i) - g))
    return lengths / lengths.sum()


@dataclass(frozen=True)
class Mesh:
    """Per phase (in the problem's order) its interval fractions, each tuple positive and summing to 1."""

    phases: tuple[tuple[str, tuple[float, ...]], ...]

    def __post_init__(self):
        for name, f in self.phases:
            a = np.asarray(f, dtype=float)
            if a.ndim != 1 or a.size < 1 or a.size > MAX_INTERVALS:
                raise InputError(f"mesh of phase {name!r}: 1 to {MAX_INTERVALS} intervals, got {a.size}")
            if not np.all(np.isfinite(a)) or np.any(a <= 0) or abs(a.sum() - 1.0) > 1e-9:
                raise InputError(f"mesh of phase {name!r}: interval fractions must be > 0 and sum to 1")

    # --- construction ---------------------------------------------------------------------------------
    @classmethod
    def uniform(cls, names: Iterable[str], intervals: int | Mapping[str, int], grade: int = 0) -> "Mesh":
        """``intervals`` per phase (one number for every phase, or a mapping by phase name), each phase's
        end intervals graded by ``grade`` (:func:`graded_fractions`)."""
        out = []
        for n in names:
            N = intervals[n] if isinstance(intervals, Mapping) else intervals
            if isinstance(N, bool) or not isinstance(N, (int, np.integer)) or not 1 <= N <= MAX_INTERVALS:
                raise InputError(f"phase {n!r}: intervals must be an integer 1 to {MAX_INTERVALS}, got {N!r}")
            if not isinstance(grade, (int, np.integer)) or not 0 <= grade <= MAX_GRADE:
                raise InputError(f"grade must be an integer 0 to {MAX_GRADE}, got {grade!r}")
            out.append((n, tuple(float(x) for x in graded_fractions(int(N), int(grade)))))
        return cls(tuple(out))

    @classmethod
    def from_dict(cls, d, where: str = "mesh") -> "Mesh":
        """From :meth:`to_dict` (``{phase: [fractions]}``, in phase order); InputError naming the key."""
        if not isinstance(d, dict) or not d:
            raise InputError(f"{where} must be an object of phase -> interval fractions")
        out = []
        for name, f in d.items():
            if not isinstance(f, list) or not all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in f):
                raise InputError(f"{where}.{name} must be a list of numbers")
            out.append((str(name), tuple(float(x) for x in f)))
        try:
            return cls(tuple(out))
        except InputError as e:
            raise InputError(f"{where}: {e}") from None

    def to_dict(self) -> dict:
        return {name: list(f) for name, f in self.phases}

    # --- queries --------------------------------------------------------------------------------------
    @property
    def names(self) -> tuple[str, ...]:
        return tuple(n for n, _ in self.phases)

    def fractions(self, phase: str) -> np.ndarray:
        """Interval lengths (N,) of ``phase`` as fractions of its duration."""
        for n, f in self.phases:
            if n == phase:
                return np.asarray(f, dtype=float)
        raise KeyError(f"mesh has no phase {phase!r} (has {', '.join(self.names)})")

    def intervals(self, phase: str) -> int:
        return len(self.fractions(phase))

    def knots(self, phase: str) -> np.ndarray:
        """Knot positions (N + 1,) in [0, 1] of ``phase``."""
        f = self.fractions(phase)
        if self.is_uniform(phase):
            return np.arange(len(f) + 1) / len(f)
        k = np.concatenate([[0.0], np.cumsum(f)])
        k[-1] = 1.0
        return k

    def is_uniform(self, phase: str) -> bool:
        f = self.fractions(phase)
        return bool(np.all(np.abs(f - 1.0 / len(f)) <= 1e-12))

    @property
    def total_intervals(self) -> int:
        return sum(len(f) for _, f in self.phases)

    def interval_of(self, phase: str, s: float) -> int:
        """The interval of ``phase`` that contains the phase time s in [0, 1]."""
        k = self.knots(phase)
        return int(np.clip(np.searchsorted(k, s, side="right") - 1, 0, len(k) - 2))

    # --- refinement -----------------------------------------------------------------------------------
    def split(self, phase: str, intervals: Iterable[int]) -> "Mesh":
        """The same mesh with the ``intervals`` of ``phase`` halved (each into two equal intervals);
        intervals that would fall below MIN_FRACTION or beyond MAX_INTERVALS are left as they are."""
        which = set(int(i) for i in intervals)
        out = []
        for n, f in self.phases:
            if n != phase:
                out.append((n, f))
                continue
            new: list[float] = []
            for i, x in enumerate(f):
                if i in which and x / 2 >= MIN_FRACTION and len(f) + len(which) <= MAX_INTERVALS:
                    new += [x / 2, x / 2]
                else:
                    new.append(x)
            total = sum(new)
            out.append((n, tuple(x / total for x in new)))
        return Mesh(tuple(out))

    def describe(self) -> str:
        """E.g. "flat 20, toe 8 (graded)"."""
        return ", ".join(f"{n} {len(f)}{'' if self.is_uniform(n) else ' (non-uniform)'}" for n, f in self.phases)


__all__ = ["Mesh", "graded_fractions", "MAX_GRADE", "MAX_INTERVALS"]
