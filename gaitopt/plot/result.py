"""Load and validate a result JSON (as written by ``gaitopt solve``) for plotting.

Only the keys the figures need are required; anything else is optional. Every problem raises
:class:`gaitopt.errors.InputError` with a one-line message naming the file and the key.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from gaitopt.errors import InputError

NQ = 15  #: chain coordinates (passive toe + 14 motorised joints)
PHASES = ("flat", "toe")

#: largest magnitude of a plotted value (larger ones are corrupt data: axis limits would overflow)
MAX_ABS = 1e12

#: trajectory key -> number of columns (None: a 1-D array)
_TRAJECTORY = {"t": None, "phase": None, "q": NQ, "tau": NQ, "ground_wrench": 6, "zmp": 2}


@dataclass(frozen=True)
class Result:
    """What the figures need from a result file. Arrays have one row per sample (N >= 2)."""

    path: Path
    gait: str
    speed: float
    urdf: str  #: as stored in the JSON (relative to the repo root, or absolute)
    t: np.ndarray  #: (N,) s
    phase: np.ndarray  #: (N,) "flat" | "toe"
    q: np.ndarray  #: (N, 15) rad
    tau: np.ndarray  #: (N, 15) N.m
    wrench: np.ndarray  #: (N, 6) fx, fy, fz (N), mx, my, mz (N.m) at the stance toe
    zmp: np.ndarray  #: (N, 2) m, relative to the stance toe
    joint_names: tuple[str, ...] | None = None
    durations: dict[str, float] = field(default_factory=dict)
    step_length: float | None = None
    step_width: float | None = None
    cost: float | None = None
    status: str | None = None
    method: str | None = None
    impactless: bool = False  #: ``options.impactless`` (the swing foot lands at rest: no impulse)
    toe_angle_deg: float | None = None  #: final toe angle q0 (deg), gait B
    params: str | None = None  #: ``model.params``: the parameter file (relative to the repo root)

    @property
    def n(self) -> int:
        return len(self.t)

    @property
    def stem(self) -> str:
        return self.path.stem

    def phase_boundaries(self) -> list[float]:
        """Times (s) where the phase changes (flat -> toe).

        ``t[0] + durations["flat"]`` when it falls between the two samples around the change (the
        solver's exact switching time), else the mid-point of those samples.
        """
        out = []
        flat = self.durations.get("flat")
        for i in np.flatnonzero(self.phase[1:] != self.phase[:-1]) + 1:
            a, b = float(self.t[i - 1]), float(self.t[i])
            tb = None if flat is None else float(self.t[0]) + flat
            out.append(tb if tb is not None and a - 1e-9 <= tb <= b + 1e-9 else 0.5 * (a + b))
        return out

    def toe_spans(self) -> list[tuple[float, float]]:
        """(start, end) times (s) of each run of "toe" samples; a run starts at its phase boundary
        (:meth:`phase_boundaries`) when it follows a flat run, at its first sample otherwise."""
        toe = self.phase == "toe"
        if not np.any(toe):
            return []
        change = np.flatnonzero(self.phase[1:] != self.phase[:-1]) + 1
        bounds = dict(zip(change.tolist(), self.phase_boundaries()))
        spans, i = [], 0
        while i < self.n:
            if not toe[i]:
                i += 1
                continue
            j = i
            while j + 1 < self.n and toe[j + 1]:
                j += 1
            end = bounds.get(j + 1, float(self.t[j])) if j + 1 < self.n else float(self.t[j])
            spans.append((bounds.get(i, float(self.t[i])), end))
            i = j + 1
        return spans

    def normalised_time(self) -> np.ndarray:
        """(t - t_0) / T in [0, 1], T the step duration (Figs. 7 and 8 of several gaits)."""
        span = float(self.t[-1] - self.t[0])
        return (self.t - self.t[0]) / span if span > 0 else np.zeros_like(self.t)

    def label(self) -> str:
        """Short legend entry naming the gait, the variant and the speed: "gait B impactless, 1.00 m/s"."""
        return f"gait {self.gait}{' impactless' if self.impactless else ''}, {self.speed:.2f} m/s"

    def title(self) -> str:
        """A one-line description for figure titles."""
        parts = [f"gait {self.gait}" + (" impactless" if self.impactless else ""), f"{self.speed:.2f} m/s"]
        if self.step_length is not None:
            parts.append(f"step {self.step_length:.3f} m")
        if self.cost is not None:
            parts.append(f"cost {self.cost:.4g}")
        return ", ".join(parts)


def _get(doc: dict, key: str, where: str, path: Path):
    if not isinstance(doc, dict):
        raise InputError(f"{path}: {where or 'top level'} is not a JSON object")
    if key not in doc:
        raise InputError(f"{path}: missing key '{where + '.' if where else ''}{key}'")
    return doc[key]


def _number(value, name: str, path: Path, optional: bool = False) -> float | None:
    if value is None and optional:
        return None
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise InputError(f"{path}: '{name}' must be a finite number, got {value!r}")
    return float(value)


def _array(value, name: str, cols: int | None, n: int | None, path: Path) -> np.ndarray:
    try:
        a = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise InputError(f"{path}: 'trajectory.{name}' is not a numeric array") from None
    want = (n if n is not None else "N",) + (() if cols is None else (cols,))
    if a.ndim != len(want) or (cols is not None and a.shape[1] != cols) or (n is not None and a.shape[0] != n):
        raise InputError(f"{path}: 'trajectory.{name}' has shape {a.shape}, expected "
                         f"({', '.join(str(w) for w in want)}{',' if len(want) == 1 else ''})")
    bad = np.argwhere(~(np.abs(a) <= MAX_ABS))  # also NaN
    if len(bad):
        idx = ", ".join(str(int(i)) for i in bad[0])
        v = float(a[tuple(bad[0])])
        what = "not finite" if not math.isfinite(v) else f"beyond +-{MAX_ABS:g}"
        more = f" (and {len(bad) - 1} more)" if len(bad) > 1 else ""
        raise InputError(f"{path}: 'trajectory.{name}[{idx}]' is {v!r}: {what}{more}")
    return a


def load_result(path: str | Path) -> Result:
    """Read and validate the result file at ``path``."""
    p = Path(path)
    if not p.is_file():
        raise InputError(f"result file not found: {p}")
    try:
        doc = json.loads(p.read_text(encoding="utf-8"))
    except UnicodeDecodeError:
        raise InputError(f"{p}: not a UTF-8 text file") from None
    except json.JSONDecodeError as e:
        raise InputError(f"{p}: invalid JSON: {e.msg} (line {e.lineno}, column {e.colno})") from None
    except OSError as e:
        raise InputError(f"cannot read {p}: {e.strerror}") from None

    gait = _get(doc, "gait", "", p)
    if not isinstance(gait, str):
        raise InputError(f"{p}: 'gait' must be a string, got {gait!r}")
    speed = _number(_get(doc, "speed", "", p), "speed", p)
    model = _get(doc, "model", "", p)
    urdf = _get(model, "urdf", "model", p)
    if not isinstance(urdf, str) or not urdf:
        raise InputError(f"{p}: 'model.urdf' must be a non-empty string")
    names = model.get("joint_names")
    if names is not None and (not isinstance(names, list) or len(names) != NQ
                              or not all(isinstance(s, str) for s in names)):
        raise InputError(f"{p}: 'model.joint_names' must be a list of {NQ} strings")

    traj = _get(doc, "trajectory", "", p)
    for k in _TRAJECTORY:
        _get(traj, k, "trajectory", p)
    t = _array(traj["t"], "t", None, None, p)
    n = len(t)
    if n < 2:
        raise InputError(f"{p}: 'trajectory.t' needs at least 2 samples, got {n}")
    if not np.all(np.isfinite(t)) or np.any(np.diff(t) < 0):
        raise InputError(f"{p}: 'trajectory.t' must be finite and non-decreasing")
    phase = traj["phase"]
    if not isinstance(phase, list) or len(phase) != n:
        raise InputError(f"{p}: 'trajectory.phase' must be a list of {n} strings")
    bad = sorted({str(s) for s in phase} - set(PHASES))
    if bad:
        raise InputError(f"{p}: 'trajectory.phase' has unknown value(s) {', '.join(bad)} "
                         f"(expected {' or '.join(PHASES)})")
    arrays = {k: _array(traj[k], k, c, n, p) for k, c in _TRAJECTORY.items() if k not in ("t", "phase")}

    durations = doc.get("durations") or {}
    if not isinstance(durations, dict):
        raise InputError(f"{p}: 'durations' must be an object")
    durations = {k: _number(v, f"durations.{k}", p) for k, v in durations.items() if v is not None}
    options = doc.get("options") or {}
    if not isinstance(options, dict):
        raise InputError(f"{p}: 'options' must be an object")
    impactless = options.get("impactless")
    impactless = False if impactless is None else impactless
    if not isinstance(impactless, bool):
        raise InputError(f"{p}: 'options.impactless' must be true or false, got {impactless!r}")
    params = model.get("params")
    if params is not None and (not isinstance(params, str) or not params):
        raise InputError(f"{p}: 'model.params' must be a non-empty string")
    return Result(
        path=p, gait=gait, speed=speed, urdf=urdf, t=t, phase=np.array(phase, dtype=str),
        q=arrays["q"], tau=arrays["tau"], wrench=arrays["ground_wrench"], zmp=arrays["zmp"],
        joint_names=tuple(names) if names is not None else None, durations=durations,
        step_length=_number(doc.get("step_length"), "step_length", p, optional=True),
        step_width=_number(doc.get("step_width"), "step_width", p, optional=True),
        cost=_number(doc.get("cost"), "cost", p, optional=True),
        status=str(doc["status"]) if doc.get("status") is not None else None,
        method=str(doc["method"]) if doc.get("method") is not None else None,
        impactless=impactless, params=params,
        toe_angle_deg=_number(doc.get("toe_angle_deg"), "toe_angle_deg", p, optional=True),
    )
