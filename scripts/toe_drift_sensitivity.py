"""Print the passive toe's drift of result files against the drift a small error in the robot's
parameters causes (1 % of a segment's mass, its centre of mass 1 cm off)::

    python scripts/toe_drift_sensitivity.py results/gait_B_1.00.json results/gait_B_1.00_spline.json
    python scripts/toe_drift_sensitivity.py results/sweep/sweep.csv     # every verified toe-gait point

One row per result with a toe phase: the plan's own drift (rad, and the largest displacement of a frame
of the robot, mm), and the largest drift over the segments with a mass 1 % higher and with a centre of
mass moved 1 cm (gaitopt.analysis.drift; the verification's threshold is 1 mm,
gaitopt.verify.check.DRIFT_TOLERANCE_M). A segment is named by the joint that carries it (st_hip_yaw: the
trunk). The plan is the file's stored samples with cubic Hermite between them: for a spline result that
is not its own interpolation, and its plan drift reads higher than its verification's. Exit 2 with one
line for a file that cannot be read."""

from __future__ import annotations

import sys


def row(name, rf) -> list[str] | None:
    from gaitopt.analysis.drift import drift_sensitivity

    traj = rf.planned_trajectory()
    s = None if traj is None else drift_sensitivity(rf.biped(), traj)
    if s is None:  # no toe phase
        return None

    def worst(d: dict) -> str:
        k = max(d, key=lambda n: d[n].max_displacement)
        return f"{d[k].max_displacement * 1e3:.3f} ({k})"

    return [name, f"{traj.durations['toe']:.3f}", f"{s.plan.reach:.3f}", f"{s.plan.max_angle:.2e}",
            f"{s.plan.max_displacement * 1e3:.2e}", worst(s.mass), worst(s.com)]


def main(argv=None) -> int:
    from gaitopt.analysis.collect import table_main

    return table_main(argv, __doc__.split("\n\n")[0],
                      ["result", "T toe s", "reach m", "plan drift rad", "plan mm", "mass +1 % mm (segment)",
                       "CoM 1 cm mm (segment)"], row)


if __name__ == "__main__":
    sys.exit(main())
