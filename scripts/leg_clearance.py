"""Print how close the legs come (the ankles' and knees' least lateral gap in the trunk's frame, the
shank axes' least 3-D distance, m) for result files or a sweep's verified points::

    python scripts/leg_clearance.py results/gait_*_1.00.json
    python scripts/leg_clearance.py results/sweep/sweep.csv      # one row per verified point

(gaitopt.analysis.legs; exit 2 with one line for a file that cannot be read.)"""

from __future__ import annotations

import sys


def row(name, rf) -> list[str]:
    from gaitopt.analysis.legs import leg_clearance

    c, bound = leg_clearance(rf), rf.spec.leg_gap
    return [name, f"{rf.cost:.1f}", f"{c.ankle_gap:.3f}", f"{c.knee_gap:.3f}", f"{c.shank_distance:.3f}",
            "foot width" if bound is None else f"{bound:g}"]


def main(argv=None) -> int:
    from gaitopt.analysis.collect import table_main

    return table_main(argv, __doc__.split("\n\n")[0],
                      ["result", "J", "ankle gap m", "knee gap m", "shank axes m", "gap bound"], row)


if __name__ == "__main__":
    sys.exit(main())
