"""The URDF's Pinocchio model: where the file is, its tree once joints are locked, its joint axes.

``biped.urdf`` of a biped description is a path relative to the description, or a package resource
``{package, path}``: the one file of the installed distribution ``package`` (``importlib.metadata``)
whose path ends with ``path`` (e.g. example-robot-data's wheel installs its URDFs under
``cmeel.prefix/share/example-robot-data/``). The model is built with a free-flyer at the URDF's root
link (the pelvis), joint 1; locking every joint that is not in a leg welds each body to its nearest
leg-joint (or root) ancestor. Angles in rad, lengths in m.
"""

from __future__ import annotations

import importlib.metadata
from pathlib import Path

import numpy as np
import pinocchio as pin

from gaitopt.errors import InputError


def resolve_urdf(raw, base: Path) -> tuple[Path, str]:
    """The URDF file of ``biped.urdf`` and a one-line statement of where it came from."""
    if isinstance(raw, str):
        path = (base / raw).resolve()
        if not path.is_file():
            raise InputError(f"biped.urdf: no file {path}")
        return path, f"file {raw} (relative to the description)"
    if not isinstance(raw, dict) or set(raw) != {"package", "path"} or not all(isinstance(v, str) for v in raw.values()):
        raise InputError("biped.urdf: expected a path or a table {package, path}")
    try:
        dist = importlib.metadata.distribution(raw["package"])
    except importlib.metadata.PackageNotFoundError:
        raise InputError(f"biped.urdf: package {raw['package']!r} is not installed "
                         f"(pip install {raw['package']})") from None
    tail = raw["path"].strip("/")
    hits = [f for f in dist.files or () if str(f) == tail or str(f).endswith("/" + tail)]
    if len(hits) != 1:
        raise InputError(f"biped.urdf: package {raw['package']} has {len(hits)} files ending in {tail!r}, not 1")
    return Path(dist.locate_file(hits[0])), f"package {raw['package']} {dist.version}: {tail}"


def welded_to(model: pin.Model, leg_joints: set[int]) -> dict[int, int]:
    """For each joint i >= 1 of ``model``: the nearest of i and its ancestors that is a leg joint or
    the root joint 1 (the body of i is welded to that joint's body once the others are locked)."""
    out = {}
    for i in range(1, model.njoints):
        j = i
        while j != 1 and j not in leg_joints:
            j = model.parents[j]
        out[i] = j
    return out


def joint_axis(data: pin.Data, j: int) -> np.ndarray:
    """The unit axis of 1-DoF revolute joint j in its own frame: the angular part of its motion
    subspace (``data`` after ``forwardKinematics``)."""
    return np.asarray(data.joints[j].S).reshape(6, -1)[3:, 0].copy()


def locked_configuration(model: pin.Model, locked: dict) -> np.ndarray:
    """``model``'s configuration: free-flyer at the identity, each joint named in ``locked`` at its
    angle (a value with ``.value``, rad or m), the others at 0."""
    v = np.zeros(model.nv)
    for name, p in locked.items():
        v[model.idx_vs[model.getJointId(name)]] = p.value
    return pin.integrate(model, pin.neutral(model), v)


__all__ = ["resolve_urdf", "welded_to", "joint_axis", "locked_configuration"]
