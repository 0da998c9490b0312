"""The writer's lock of a sweep store (gaitopt.sweep.lock, issue 18): a second writer waits for the
first (saying so), then reads the store as the first left it; the lock goes with its holder, even
after kill -9; a second writer in the same process is refused in one line."""

import io
import signal
import subprocess
import sys
import time

import pytest

from gaitopt.errors import InputError
from gaitopt.sweep.store import SweepStore, read_csv

#: hold the store's lock in another process: put one row, say "locked", wait for a line on stdin
HOLDER = """
import sys
from gaitopt.sweep.store import SweepStore
sys.path.insert(0, sys.argv[2])
from test_sweep_store import outcome
with SweepStore(sys.argv[1], {"nodes": 8}) as st:
    kept = outcome("cold", "optimal", 3.0, speed=0.4)
    st.put("A", 0.4, "grid", 8, kept, [kept], {})
    print("locked", flush=True)
    sys.stdin.readline()
"""


@pytest.fixture
def holder(tmp_path):
    from pathlib import Path

    out = tmp_path / "sweep"
    p = subprocess.Popen([sys.executable, "-c", HOLDER, str(out), str(Path(__file__).parent)], stdin=subprocess.PIPE,
                         stdout=subprocess.PIPE, text=True)
    try:
        assert p.stdout.readline().strip() == "locked"
        yield out, p
    finally:
        p.kill()
        p.wait()


def test_a_second_writer_waits_then_sees_the_first_writers_rows(holder):
    """Before: two sweeps into one --out both exited 0 and the CSV held only the second's row."""
    out, p = holder
    release_at = time.monotonic() + 1.5

    def release_later():
        while time.monotonic() < release_at:
            time.sleep(0.05)
        p.stdin.write("done\n")
        p.stdin.flush()

    import threading

    threading.Thread(target=release_later, daemon=True).start()
    stream = io.StringIO()
    t0 = time.monotonic()
    with SweepStore(out, {"nodes": 8}, stream) as st:
        waited = time.monotonic() - t0
        assert st.get("A", 0.4)["status"] == "optimal"  # read after the first writer had finished
    assert waited >= 1.0, waited
    message = stream.getvalue().strip().splitlines()
    assert len(message) == 1 and f"being written by another sweep (pid {p.pid})" in message[0] and "waiting" in message[0]
    assert [r["speed"] for r in read_csv(out / "sweep.csv")] == ["0.4"]


def test_the_lock_goes_with_a_killed_holder(holder):
    out, p = holder
    p.send_signal(signal.SIGKILL)
    p.wait()
    stream = io.StringIO()
    t0 = time.monotonic()
    with SweepStore(out, {"nodes": 8}, stream):
        assert time.monotonic() - t0 < 1.0 and stream.getvalue() == ""


def test_a_second_writer_in_the_same_process_is_refused(tmp_path):
    with SweepStore(tmp_path, {"nodes": 8}):
        with pytest.raises(InputError, match="already open for writing in this process") as err:
            SweepStore(tmp_path, {"nodes": 8})
        assert "\n" not in str(err.value)
    SweepStore(tmp_path, {"nodes": 8}).close()  # released: open again
