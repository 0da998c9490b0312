"""Results to analyse, named: result files, and the verified points of sweep CSVs (for the scripts that
print one row per result, e.g. ``scripts/trunk_posture.py``, ``scripts/torque_smoothness.py``)."""

from __future__ import annotations

from pathlib import Path


def named_results(paths):
    """Yield (name, ResultFile): a .csv path gives its sweep's verified points ("<gait> <speed> m/s"), any
    other path the result file itself (its file name)."""
    from gaitopt.result import ResultFile
    from gaitopt.sweep.store import read_csv

    for p in map(Path, paths):
        if p.suffix == ".csv":
            for r in read_csv(p):
                if r["status"] == "optimal":
                    yield f"{r['gait']} {float(r['speed']):g} m/s", ResultFile.load(p.parent / r["json"])
        else:
            yield p.name, ResultFile.load(p)



def table_main(argv, description: str, header: list[str], row) -> int:
    """The main of a script that prints a Markdown table of one row per result: ``row(name, rf)`` -> the
    row's cells (str) for ``header``, or None for a result the table does not apply to; files from the
    command line (result JSONs or sweep CSVs). Exit 0, or 2 with one line on stderr for a file that
    cannot be read."""
    import argparse
    import sys

    from gaitopt.errors import InputError

    ap = argparse.ArgumentParser(description=description)
    ap.add_argument("files", nargs="+", help="result JSON files or sweep CSVs")
    args = ap.parse_args(argv)
    print("| " + " | ".join(header) + " |")
    print("|" + "---|" * len(header))
    try:
        for name, rf in named_results(args.files):
            cells = row(name, rf)
            if cells is not None:
                print("| " + " | ".join(cells) + " |")
    except (InputError, OSError, KeyError, ValueError) as e:
        print(f"error: {' '.join(str(e).split())}", file=sys.stderr)
        return 2
    return 0


__all__ = ["named_results", "table_main"]
