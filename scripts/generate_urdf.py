"""Regenerate a robot's URDF from its parameter file (the single source of truth).

    python scripts/generate_urdf.py [problems/hydroid/hydroid.toml]

Writes the URDF beside the parameter file, atomically. tests/test_robot_urdf.py proves the committed
URDF equals a fresh generation.
"""

import sys
from pathlib import Path

from gaitopt.errors import InputError
from gaitopt.io import atomic_write_text
from gaitopt.robot.model import default_params_path, urdf_path_for
from gaitopt.robot.params import load_params
from gaitopt.robot.urdf import generate_urdf


def main(argv: list[str]) -> int:
    try:
        path = Path(argv[0]) if argv else default_params_path()
        params = load_params(path)
        out = urdf_path_for(params.path)
        atomic_write_text(out, generate_urdf(params))
    except InputError as e:
        print(f"generate_urdf: error: {e}", file=sys.stderr)
        return 2
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
