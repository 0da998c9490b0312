"""Issue 16, lever 3: Fatrop (the structure-exploiting solver in the CasADi wheel) against Ipopt, on gait A.

Three solves of gait A at one speed on N uniform intervals, from the same start (the committed optimum
``--guess``, resampled on the mesh), one after another in this process, every event term hard:

* ``dt, Ipopt``: the production transcription (:mod:`gaitopt.transcription.nlp`: per-point derivatives
  assembled by hand, MUMPS), Ipopt's default barrier settings;
* ``stage-wise, Ipopt``: the same NLP in stage-wise order (:mod:`gaitopt.transcription.stagewise`;
  derivatives by CasADi's AD), the same Ipopt;
* ``stage-wise, Fatrop``: that NLP by Fatrop, given its structure (nx, nu, ng per stage);
* ``Fatrop from dt's opt.``: Fatrop from dt's optimum of the first row, with warm barrier settings;
* ``fixed start, ...``: the diagnostic without carried states (``stagewise.build(..., start)``: dt's
  optimal duration and first state held fixed, x_k = (q, v, a)), by Ipopt and by Fatrop from the same
  start, and by Fatrop from dt's optimum.

Each optimum is mapped to dt's layout and verified on the 4x grid. Prints one row per solve: status,
iterations, wall time, time per iteration, the solver's own share of it (Ipopt without its callbacks;
Fatrop's search-direction time), J, and the verification. ``--json`` writes the rows.

    python scripts/fatrop_experiment.py --nodes 10 [--speed 1.0] [--max-iter 200] [--json OUT]
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))


def _verified(problem, method, values) -> tuple[bool, float]:
    from gaitopt.transcription.blocks import IMPULSE, V_PLUS
    from gaitopt.verify import verify

    rep = verify(problem, method.trajectory(problem, values), np.ravel(values[V_PLUS]), np.ravel(values[IMPULSE]))
    return bool(rep.passed), float(rep.max_violation)


def run_dt(tp):
    """dt's NLP ``tp`` by Ipopt from its initial guess."""
    from gaitopt.transcription.ipopt import solve

    r = solve(tp)
    return dict(status=r.status, success=r.success, iterations=r.iterations, wall=r.wall_time,
                solver_own=r.timing["ipopt"], cost=r.cost), r.values


#: Fatrop's barrier settings from an optimum (as dt's warm stages': gaitopt.solve.stage.WARM_START_OPTIONS)
FATROP_WARM = {"fatrop.mu_init": 1e-4, "fatrop.bound_push": 1e-6}


def run_stagewise(sw, name, x0, max_iter, options=None):
    """The stage-wise NLP ``sw`` by ``name`` ("ipopt" or "fatrop") from the scaled ``x0``."""
    from gaitopt.transcription.ipopt import ipopt_timing
    from gaitopt.transcription.nlp import J_REF

    key = "fatrop.max_iter" if name == "fatrop" else "ipopt.max_iter"
    S = sw.solver(name, {key: max_iter, **(options or {})})
    t0 = time.perf_counter()
    sol = S(x0=np.clip(x0, sw.lbx, sw.ubx), p=[sw.problem.speed, 1.0], lbx=sw.lbx, ubx=sw.ubx, lbg=sw.lbg, ubg=sw.ubg)
    wall = time.perf_counter() - t0
    st = S.stats()
    own = float(st["fatrop"]["compute_sd_time"]) if name == "fatrop" else ipopt_timing(st)["ipopt"]
    x = np.array(sol["x"]).ravel()
    return dict(status=str(st["return_status"]), success=bool(st["success"]), iterations=int(st["iter_count"]),
                wall=wall, solver_own=own, cost=float(sol["f"]) * J_REF), sw.dt_values(x)


def main(argv=None) -> int:
    from gaitopt.errors import InputError
    from gaitopt.io import atomic_write_json, check_writable
    from gaitopt.provenance import provenance
    from gaitopt.problem.gait import problem_of
    from gaitopt.problem.spec import GaitSpec
    from gaitopt.result.file import ResultFile
    from gaitopt.transcription import stagewise
    from gaitopt.transcription.hermite_simpson import HermiteSimpson
    from gaitopt.transcription.nlp import transcribe

    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--nodes", type=int, default=10, help="uniform intervals (default 10)")
    ap.add_argument("--speed", type=float, default=1.0, help="m/s (default 1.0)")
    ap.add_argument("--guess", default=str(ROOT / "results" / "gait_A_1.00.json"), help="the start (a gait A result)")
    ap.add_argument("--max-iter", type=int, default=200, help="each solver's iteration cap (default 200)")
    ap.add_argument("--json", help="write the rows here")
    a = ap.parse_args(argv)
    try:
        if not 2 <= a.nodes <= 60:
            raise InputError(f"--nodes must be 2 to 60, got {a.nodes}")
        if not Path(a.guess).is_file():
            raise InputError(f"--guess: no such file {a.guess}")
        if a.json:
            check_writable(a.json)
        problem = problem_of(GaitSpec("A", a.speed))
        ws = ResultFile.load(a.guess).warm_start(problem.dyn)
    except InputError as e:
        print(f"fatrop_experiment: {e}", file=sys.stderr)
        return 2
    method = HermiteSimpson(a.nodes)
    tp = transcribe(problem, method, {"ipopt.max_iter": a.max_iter}, elastic=False)
    tp.start_from(ws.trajectory, ws.values)
    values = tp.layout.unpack(tp.layout.initial())  # the start, on dt's layout
    rows = []

    def record(label, row, vals):
        row["verified"], row["max_violation"] = _verified(problem, method, vals)
        row.update(solve=label, nodes=a.nodes, speed=a.speed)
        rows.append(row)
        per = 1e3 / max(row["iterations"], 1)
        print(f"{label:24s} {str(row['status']):28s} {row['iterations']:4d} it  {row['wall']:7.1f} s  "
              f"{per * row['wall']:6.0f} ms/it (solver {per * row['solver_own']:5.0f})  "
              f"J {row['cost']:9.1f}  {'verified' if row['verified'] else 'not verified'} "
              f"({row['max_violation']:.1e})", flush=True)

    row, optimum = run_dt(tp)
    record("dt, Ipopt", row, optimum)
    sw = stagewise.build(problem, a.nodes)
    # the diagnostic without carried states: dt's optimal duration and first state held fixed
    ph, nq = problem.phases[0].name, problem.biped.dims.nq
    z, T = optimum[f"{ph}.z"], float(np.ravel(optimum[f"{ph}.T"])[0])
    fixed = stagewise.build(problem, a.nodes, {"T": T, "q": z[:nq, 0], "v": z[nq:2 * nq, 0]})
    for label, nlp, name, start, options in (
            ("stage-wise, Ipopt", sw, "ipopt", values, None),
            ("stage-wise, Fatrop", sw, "fatrop", values, None),
            ("Fatrop from dt's opt.", sw, "fatrop", optimum, FATROP_WARM),
            ("fixed start, Ipopt", fixed, "ipopt", values, None),
            ("fixed start, Fatrop", fixed, "fatrop", values, None),
            ("fixed, Fatrop from opt.", fixed, "fatrop", optimum, FATROP_WARM)):
        record(label, *run_stagewise(nlp, name, nlp.pack(start), a.max_iter, options))
    if a.json:
        atomic_write_json(a.json, {"rows": rows, "command": "python scripts/fatrop_experiment.py " + " ".join(
            argv if argv is not None else sys.argv[1:]), **provenance()})
    return 0


if __name__ == "__main__":
    sys.exit(main())
