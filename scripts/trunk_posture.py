"""Print the trunk's posture (pitch, roll, largest tilt from the vertical, deg) of result files or of a
sweep's verified points::

    python scripts/trunk_posture.py results/gait_*_1.00.json
    python scripts/trunk_posture.py results/sweep/sweep.csv      # one row per verified point

(gaitopt.analysis.posture; exit 2 with one line for a file that cannot be read.)"""

from __future__ import annotations

import sys


def row(name, rf) -> list[str]:
    from gaitopt.analysis.posture import trunk_posture

    p, bound = trunk_posture(rf), rf.spec.max_trunk_tilt
    return [name, f"{rf.cost:.1f}", f"{p.pitch[0]:.1f} to {p.pitch[1]:.1f}", f"{p.roll[0]:.1f} to {p.roll[1]:.1f}",
            f"{p.max_tilt:.1f}", "-" if bound is None else f"{bound:g}"]


def main(argv=None) -> int:
    from gaitopt.analysis.collect import table_main

    return table_main(argv, __doc__.split("\n\n")[0],
                      ["result", "J", "trunk pitch deg", "trunk roll deg", "max tilt deg", "tilt bound deg"], row)


if __name__ == "__main__":
    sys.exit(main())
