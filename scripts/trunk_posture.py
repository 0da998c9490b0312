"""Print the trunk's posture (pitch, roll, largest tilt from the vertical, deg) of result files or of a
sweep's verified points::

    python scripts/trunk_posture.py results/gait_*_1.00.json
    python scripts/trunk_posture.py results/sweep/sweep.csv      # one row per verified point

(gaitopt.analysis.posture; exit 2 with one line for a file that cannot be read.)"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path


def rows(paths):
    from gaitopt.result import ResultFile
    from gaitopt.sweep.store import read_csv

    for p in map(Path, paths):
        if p.suffix == ".csv":
            for r in read_csv(p):
                if r["status"] == "optimal":
                    yield f"{r['gait']} {float(r['speed']):g} m/s", ResultFile.load(p.parent / r["json"])
        else:
            yield p.name, ResultFile.load(p)


def main(argv=None) -> int:
    from gaitopt.analysis.posture import trunk_posture
    from gaitopt.errors import InputError

    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("files", nargs="+", help="result JSON files or sweep CSVs")
    args = ap.parse_args(argv)
    print("| result | J | trunk pitch deg | trunk roll deg | max tilt deg | tilt bound deg |")
    print("|---|---|---|---|---|---|")
    try:
        for name, rf in rows(args.files):
            p = trunk_posture(rf)
            bound = rf.spec.max_trunk_tilt
            print(f"| {name} | {rf.cost:.1f} | {p.pitch[0]:.1f} to {p.pitch[1]:.1f} | {p.roll[0]:.1f} to "
                  f"{p.roll[1]:.1f} | {p.max_tilt:.1f} | {'-' if bound is None else f'{bound:g}'} |")
    except (InputError, OSError, KeyError) as e:
        print(f"error: {' '.join(str(e).split())}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
