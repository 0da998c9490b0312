"""Print how much each result's torques vary: the worst motorised joints' total variation over range
(issue 17, goal 5: at most 4), for result files or a sweep's verified points::

    python scripts/torque_smoothness.py results/gait_*_1.00.json
    python scripts/torque_smoothness.py results/sweep/sweep.csv      # one row per verified point

(gaitopt.analysis.smoothness; exit 2 with one line for a file that cannot be read.)"""

from __future__ import annotations

import sys


def row(name, rf) -> list[str]:
    from gaitopt.analysis.smoothness import result_torque_variation

    (j0, r0), (j1, r1) = result_torque_variation(rf).worst(2)
    tc = rf.spec.torque_rate
    return [name, f"{rf.cost:.1f}", f"{j0} {r0:.1f}", f"{j1} {r1:.1f}", "-" if tc is None else f"{tc:g}"]


def main(argv=None) -> int:
    from gaitopt.analysis.collect import table_main
    from gaitopt.analysis.smoothness import MAX_RATIO

    return table_main(argv, __doc__.split("\n\n")[0],
                      ["result", "J", f"worst TV/range (goal <= {MAX_RATIO:g})", "next", "torque-rate t_c s"], row)


if __name__ == "__main__":
    sys.exit(main())
