"""A stopped study ends its worker processes (railgen.solvers.parallel).

Each test starts a parent process that runs cases on two local workers, waits until the workers exist, stops the
parent (SIGTERM as ``timeout`` or a batch scheduler sends it, SIGINT, SIGKILL, or an exception raised in a case) and
checks that no worker it had survives it.  Linux's /proc is read directly (the workers' parent is known by pid).
"""
from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

pytestmark = pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="reads processes from Linux's /proc")


def _children(pid: int) -> list[int]:
    out = []
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                stat = (entry / "stat").read_text()
            except OSError:
                continue
            fields = stat.rsplit(")", 1)[1].split()
            if int(fields[1]) == pid and fields[0] != "Z":
                out.append(int(entry.name))
    return out


def _alive(pid: int) -> bool:
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return False
    return stat.rsplit(")", 1)[1].split()[0] != "Z"            # a zombie has ended; only its entry is left


def _as_in_a_terminal():
    """The parent's SIGINT as a user's terminal gives it (default, not blocked).  A test run started as a background
    job of a non-interactive shell (CI) ignores SIGINT, and exec keeps an ignored signal: the parent would ignore
    the Ctrl-C the test sends (it found that: the parent went on waiting for its cases)."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)
    signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT})


def _start_and_wait_for_workers(cmd, n=2, timeout=120.0):
    # faulthandler armed: a parent that does not end is made to print where each of its threads is (SIGABRT)
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            env={**os.environ, "PYTHONFAULTHANDLER": "1"}, preexec_fn=_as_in_a_terminal)
    t0 = time.monotonic()
    while time.monotonic() - t0 < timeout:
        kids = _children(proc.pid)
        if len(kids) >= n:
            time.sleep(0.5)                    # the workers have started their cases
            return proc, _children(proc.pid)
        if proc.poll() is not None:
            raise AssertionError(f"the parent ended before its workers started: {proc.communicate()}")
        time.sleep(0.1)
    proc.kill()
    raise AssertionError(f"no {n} workers within {timeout} s")


def _assert_workers_end(proc, workers, timeout=15.0):
    try:
        proc.wait(timeout=60)
    except subprocess.TimeoutExpired:
        proc.send_signal(signal.SIGABRT)
        _, err = proc.communicate(timeout=30)
        for w in workers:
            if _alive(w):
                os.kill(w, signal.SIGKILL)
        raise AssertionError(f"the stopped parent did not end within 60 s; its threads:\n{err[-6000:]}") from None
    t0 = time.monotonic()
    while time.monotonic() - t0 < timeout and any(_alive(w) for w in workers):
        time.sleep(0.1)
    survivors = [w for w in workers if _alive(w)]
    for w in survivors:                        # do not leave them to the next test
        os.kill(w, signal.SIGKILL)
    assert not survivors, f"worker processes {survivors} outlived their parent (rc {proc.returncode})"


API = [sys.executable, "-c",
       "import time\nfrom railgen.solvers.parallel import run_cases\n"
       "run_cases(time.sleep, [120.0] * 4, workers=2, progress=False)\n"]


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGINT, signal.SIGKILL])
def test_no_worker_survives_a_stopped_parent(sig):
    """The API path: SIGINT raises in the parent (KeyboardInterrupt), SIGTERM and SIGKILL end it at once and the
    kernel ends the workers (PR_SET_PDEATHSIG)."""
    proc, workers = _start_and_wait_for_workers(API)
    assert len(workers) == 2
    proc.send_signal(sig)
    _assert_workers_end(proc, workers)


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGINT])
def test_no_worker_survives_a_study_stopped_mid_run(sig, tmp_path):
    """The console script mid-study: a Monte Carlo study of long simulations on two workers, stopped."""
    cmd = [sys.executable, "-c", "import sys; from railgen.cli import main; sys.exit(main(sys.argv[1:]))", "study", "monte-carlo", "--geometry", "linear:0.1,2.5,0.04",
           "--seeds", "0,1,2,3", "--duration", "3000", "--workers", "2", "--out", str(tmp_path)]
    proc, workers = _start_and_wait_for_workers(cmd)
    assert len(workers) == 2
    proc.send_signal(sig)
    _assert_workers_end(proc, workers)
    assert proc.returncode != 0                # stopped, not finished
    assert not list(tmp_path.glob("*.csv"))    # and nothing written as if it had finished


def test_a_failed_case_ends_the_pool_and_the_next_sweep_gets_a_new_one():
    from railgen.solvers import parallel
    with pytest.raises(TypeError):
        parallel.run_cases(time.sleep, [0.01, "not a duration", 0.01], workers=2, progress=False)
    assert 2 not in parallel._POOL             # the failed sweep's pool is gone, its workers with it
    assert parallel.run_cases(abs, [-1, -2, 3], workers=2, progress=False) == [1, 2, 3]
