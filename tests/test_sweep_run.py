"""A tiny sweep end to end (gait A, N = 6, one start per point, seeded from the committed 1 m/s
result): the CLI with 2 local worker processes, the same tasks on a Dask LocalCluster, and a run
killed with SIGKILL then resumed, all giving the same CSV (timings aside). The 3 m/s point is
infeasible on this robot and must be recorded with Ipopt's status and the failed constraints."""

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from gaitopt.sweep.store import VOLATILE, read_csv

ROOT = Path(__file__).resolve().parent.parent
#: the anthropometric robot's gait A: the sweep runs on the suite's default robot, the anthropometric one
SEED = ROOT / "results" / "hydroid-anthropometric" / "gait_A_1.00.json"
ARGS = ["--gaits", "A", "--speeds", "1.0,3.0", "--nodes", "6", "--starts", "1", "--max-iter", "100",
        "--stop-after", "1", "--tol", "2.5", "--seed", f"A={SEED}"]


def stable(path):
    return [{k: v for k, v in r.items() if k not in VOLATILE} for r in read_csv(path)]


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    from gaitopt.cli import main

    out = tmp_path_factory.mktemp("local")
    assert main(["sweep", *ARGS, "--workers", "2", "--out", str(out)]) == 0
    return out


def test_local_sweep_records_every_point(reference):
    rows = read_csv(reference / "sweep.csv")
    assert [(r["gait"], r["speed"], r["kind"]) for r in rows] == [("A", "1.0", "grid"), ("A", "3.0", "grid")]
    ok, bad = rows
    assert ok["status"] == "optimal" and ok["start"] == f"seed:{SEED.name}" and float(ok["max_violation"]) <= 1e-6
    assert bad["status"] != "optimal" and bad["start"] == "continuation:1"
    assert bad["return_status"] and bad["failed"]  # Ipopt's status and the violated constraints
    for r in rows:
        assert (reference / r["json"]).is_file()
    # the kept JSON is a full result file, and the rerun of a finished sweep computes nothing
    from gaitopt.result import ResultFile

    assert ResultFile.load(reference / ok["json"]).speed == 1.0


def test_a_finished_sweep_reruns_with_nothing_to_do(reference, capsys):
    from gaitopt.cli import main

    before = (reference / "sweep.csv").read_text()
    assert main(["sweep", *ARGS, "--workers", "1", "--out", str(reference)]) == 0
    assert "0 points computed (2 already done)" in capsys.readouterr().err
    assert (reference / "sweep.csv").read_text() == before


def test_dask_local_cluster_gives_the_same_csv(reference, tmp_path):
    distributed = pytest.importorskip("distributed", reason="needs the distributed extra (dask[distributed])")
    from gaitopt.cli import main

    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=False,
                                  dashboard_address=None) as cluster:
        assert main(["sweep", *ARGS, "--scheduler", cluster.scheduler_address, "--out", str(tmp_path)]) == 0
    assert stable(tmp_path / "sweep.csv") == stable(reference / "sweep.csv")


def test_killed_sweep_resumes_to_the_same_csv(reference, tmp_path):
    cmd = [sys.executable, "-m", "gaitopt", "sweep", *ARGS, "--workers", "1", "--out", str(tmp_path)]
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    csv = tmp_path / "sweep.csv"
    try:
        deadline = time.monotonic() + 120
        while not csv.is_file() and proc.poll() is None and time.monotonic() < deadline:
            time.sleep(0.05)
        os.killpg(proc.pid, signal.SIGKILL)  # after the first point, during the second
    finally:
        proc.wait()
    assert proc.returncode == -signal.SIGKILL
    assert len(read_csv(csv)) == 1  # the point in flight is lost, the finished one kept
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    assert "1 points computed (1 already done)" in done.stderr
    assert stable(csv) == stable(reference / "sweep.csv")


def test_bad_input_is_one_line(tmp_path, capsys):
    from gaitopt.cli import main

    assert main(["sweep", "--gaits", "C", "--out", str(tmp_path)]) == 2
    assert main(["sweep", "--speeds", "1:0:0.1", "--out", str(tmp_path)]) == 2
    assert main(["sweep", "--seed", "A=/nonexistent.json", "--gaits", "A", "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 3 and all(line.startswith("gaitopt: error: ") for line in err)
    assert not (tmp_path / "sweep.csv").exists()


# --- issue 18, cause 4: concurrent sweeps, orphan workers (the fake start runner: no solve) ----------

FAKE = ["--gaits", "A", "--starts", "1", "--nodes", "6", "--stop-after", "1", "--tol", "2.5"]


def _fake_sweep(args, start_s=0.0, **kw):
    import sweep_fakes

    env = {**os.environ, "FAKE_START_S": str(start_s)}
    return subprocess.Popen([sys.executable, "-c", sweep_fakes.DRIVER, "sweep", *FAKE, *args], env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, **kw)


def test_two_sweeps_into_one_store_both_complete(tmp_path):
    """Before: two sweeps into one --out (speeds 0.9 and 0.95) both exited 0 and the CSV held only the
    0.95 row. Now the second waits for the first's lock, then adds its row to the first's."""
    out = tmp_path / "sweep"
    first = _fake_sweep(["--speeds", "0.9", "--workers", "1", "--out", str(out)], start_s=3.0)
    try:
        deadline = time.monotonic() + 60
        lock = out / "sweep.lock"
        while not (lock.is_file() and lock.read_text().strip() == str(first.pid)) and time.monotonic() < deadline:
            assert first.poll() is None, first.communicate()
            time.sleep(0.02)
        second = _fake_sweep(["--speeds", "0.95", "--workers", "1", "--out", str(out)])
        _, err2 = second.communicate(timeout=120)
        _, err1 = first.communicate(timeout=120)
    finally:
        first.kill()
        first.wait()
    assert first.returncode == 0, err1
    assert second.returncode == 0, err2
    assert f"being written by another sweep (pid {first.pid}); waiting" in err2
    rows = read_csv(out / "sweep.csv")
    assert [(r["gait"], r["speed"], r["status"]) for r in rows] == [("A", "0.9", "optimal"), ("A", "0.95", "optimal")]


def _children(pid: int) -> list[int]:
    kids = []
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if int(fields[1]) == pid:
            kids.append(int(stat.parent.name))
    return kids


def _alive(pid: int) -> bool:
    try:
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0] != "Z"
    except (OSError, IndexError):
        return False


@pytest.mark.skipif(not Path("/proc/self/stat").is_file(), reason="needs Linux /proc")
def test_workers_end_when_the_driver_is_killed(tmp_path):
    """Before: kill -9 of the driver left its workers and the resource tracker alive, asleep on a pipe,
    290 MB each, for as long as anyone waited. Now they end within seconds of it."""
    driver = _fake_sweep(["--speeds", "1.0", "--starts", "2", "--workers", "2", "--out", str(tmp_path / "sweep")],
                         start_s=120.0, start_new_session=True)
    try:
        deadline = time.monotonic() + 60
        while len(_children(driver.pid)) < 3 and time.monotonic() < deadline:  # 2 workers + the resource tracker
            assert driver.poll() is None, driver.communicate()
            time.sleep(0.05)
        time.sleep(1.0)  # the workers are in their starts (120 s each)
        procs = _children(driver.pid)
        assert len(procs) >= 3, procs
        os.kill(driver.pid, signal.SIGKILL)
        driver.wait()
        t0 = time.monotonic()
        while any(_alive(p) for p in procs) and time.monotonic() - t0 < 5.0:
            time.sleep(0.05)
        left = [p for p in procs if _alive(p)]
        assert not left, f"alive {time.monotonic() - t0:.1f} s after the driver's kill -9: {left}"
    finally:
        try:
            os.killpg(driver.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
        driver.wait()
