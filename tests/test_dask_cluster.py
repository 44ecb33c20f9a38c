"""The sweep on a real Dask cluster: scheduler and workers as separate processes, one worker killed mid-sweep.

The CLI (``jumpilc sweep --scheduler``) runs a 2 x 2 grid on a scheduler and two single-threaded
workers started with the ``dask`` command line tool. Once both workers are mid-cell (a trial log
written, no summary yet), one worker (its nanny and its worker process) is SIGKILLed: its cells
are rescheduled on the surviving worker, which resumes the half-written run folder (the trials on
disk are read back, not rerun). Every number of the result must equal a run in one process.
"""

import json
import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest

from jumpilc_core import experiments, ilc
from jumpilc_core.experiments import sweep
from jumpilc_core.ilc import transfer

DASK = Path(sys.executable).with_name("dask")
GRID = {"x_cm": [55, 70], "z_cm": [5, 35], "ground": ["hard"], "max_trials": 3}
"""Cells that take two or three trials from the learned 40 cm jump, so that both workers are mid-cell at once (the tiny
grid's cells are reached in one or two), and whose TO references solve in a few seconds (a cell first solves its own,
ilc.transfer; a short, high box's TO can fail only after a minute). The test solves them before the sweep: with a solve
at the start of each cell, the two workers' trials could miss each other (a clean-clone run failed so, 2026-12-19)."""
TIMEOUT_S = 120
"""Generous bound on every wait (cluster start, the sweep); the test takes a few seconds."""

pytestmark = pytest.mark.skipif(not DASK.exists(), reason=f"no Dask command line tool at {DASK}")


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _spawn(log: Path, *args) -> subprocess.Popen:
    """``args`` as a process in its own session (so its children die with it); output to ``log``."""
    with open(log, "wb") as f:
        return subprocess.Popen([str(a) for a in args], stdout=f, stderr=subprocess.STDOUT,
                                start_new_session=True, cwd=experiments.ROOT)


def _kill(proc: subprocess.Popen) -> None:
    """SIGKILL ``proc``'s session (a worker's nanny and its worker process), then reap it."""
    try:
        os.killpg(proc.pid, signal.SIGKILL)
    except ProcessLookupError:
        pass
    proc.wait()


@pytest.fixture
def cluster(tmp_path):
    """A starter of ``dask scheduler`` and two ``dask worker`` processes (w0, w1; 1 thread each): ``start()`` gives
    (address, workers). The test starts it once its skill is learned: the scheduler's idle timeout runs from its
    start, and a cluster started before two minutes of learning on a loaded machine could shut down before the
    client connected (issue 43)."""
    procs = []

    def start():
        port = _free_port()
        address = f"tcp://127.0.0.1:{port}"
        # the idle and death timeouts end the processes should this fixture itself be killed
        procs.append(_spawn(tmp_path / "scheduler.log", DASK, "scheduler", "--host", "127.0.0.1", "--port", port,
                            "--no-dashboard", "--idle-timeout", f"{TIMEOUT_S}s"))
        for i in range(2):  # the package imported at start, not by the first task
            procs.append(_spawn(tmp_path / f"w{i}.log", DASK, "worker", address, "--name", f"w{i}", "--nworkers", 1,
                                "--nthreads", 1, "--no-dashboard", "--death-timeout", TIMEOUT_S,
                                "--preload", "jumpilc_core.experiments.sweep"))
        return address, procs[1:]

    try:
        yield start
    finally:
        for p in reversed(procs):
            _kill(p)


def _wait_for_workers(client, workers: list[subprocess.Popen], logs: Path) -> dict:
    """Wait until every worker process has joined the scheduler; their {name: address}."""
    t0 = time.monotonic()
    while len(info := client.scheduler_info()["workers"]) < len(workers):
        dead = [p.args for p in workers if p.poll() is not None]
        assert not dead, f"a worker exited: {dead}; see {logs}"
        assert time.monotonic() - t0 < TIMEOUT_S, f"workers did not join; see {logs}"
        time.sleep(0.05)
    return {w["name"]: a for a, w in info.items()}


def _mid_cell_trials(out: Path, proc: subprocess.Popen) -> dict:
    """Wait until two cells of the sweep in ``out`` are mid-run (a trial log, no summary): both workers are.

    Returns those cells' trial logs and their modification times.
    """
    t0 = time.monotonic()
    while True:
        running = [c for c in (out / "cells").glob("*") if not (c / "summary.json").exists()]
        logs = {p: p.stat().st_mtime_ns for c in running for p in c.glob("trials/trial_*.npz")}
        if len({p.parent.parent for p in logs}) >= 2:
            return logs
        assert proc.poll() is None, "the sweep ended before two cells were running at once"
        assert time.monotonic() - t0 < TIMEOUT_S, "no two cells running at once"
        time.sleep(0.005)


def _solve_references(skill: Path) -> None:
    """Each cell's TO reference, solved (or found) before the sweep, as a cell would (:mod:`jumpilc_core.ilc.transfer`)."""
    params = ilc.Start.from_skill(skill).robot_params
    for x in GRID["x_cm"]:
        for z in GRID["z_cm"]:
            try:
                transfer.target_reference(ilc.Target(x / 100, z / 100), params)
            except RuntimeError:  # recorded; the cell learns from the skill itself
                pass


def _numbers(out: Path) -> dict:
    """Per cell: its row (folder left out) and its summary (QP wall times and the start's path left out); the map's CSV."""
    rows = json.loads((out / "sweep.json").read_text())["cells"]
    cells = {}
    for r in rows:
        s = json.loads((out / "cells" / r["cell"] / "summary.json").read_text())
        s["trials"] = [{k: v for k, v in t.items() if k != "qp_solve_s"} for t in s["trials"]]
        s["start"] = {k: v for k, v in s["start"].items() if k != "path"}  # a transfer lives in its own cell folder
        cells[r["cell"]] = {"row": {k: v for k, v in r.items() if k != "folder"}, "summary": s}
    return {"cells": cells, "csv": (out / "generalisation_map.csv").read_text()}


def test_sweep_on_a_cluster_survives_a_killed_worker_and_equals_one_process(tmp_path, cluster):
    from distributed import Client

    skill = experiments.simple_skill(tmp_path, "fwd40", 2)
    _solve_references(skill)  # so that both workers start their cells' trials at once, not after a TO solve each
    address, workers = cluster()  # after the learning: the scheduler's idle timeout starts now
    out, log = tmp_path / "cluster", tmp_path / "sweep.log"
    grid = tmp_path / "grid.yaml"
    grid.write_text(json.dumps(GRID))  # JSON is YAML
    with Client(address, timeout=TIMEOUT_S) as client:
        victim = _wait_for_workers(client, workers, tmp_path)["w0"]
        # every worker's kernels loaded before the sweep (a one-trial run each), so both start their cells at once: a
        # worker still loading its numba kernels let the other finish the grid's fast cells alone (a clean clone, stop 46)
        client.run(lambda: __import__("jumpilc_core.sim.learning", fromlist=["warm_up"]).warm_up(1))
        with open(log, "wb") as err:
            proc = subprocess.Popen([sys.executable, "-m", "jumpilc_core", "sweep", "--skill", str(skill), "--grid",
                                     str(grid), "--out", str(out), "--scheduler", address],
                                    stdout=subprocess.PIPE, stderr=err, cwd=experiments.ROOT)
        try:
            half_done = _mid_cell_trials(out, proc)
            in_flight = client.processing(victim)[victim]
            _kill(workers[0])
            rows = sweep.sweep(skill, grid, tmp_path / "one", workers=1)  # the reference, meanwhile
            stdout, _ = proc.communicate(timeout=TIMEOUT_S)
        finally:
            if proc.poll() is None:
                proc.kill()
                proc.wait()
        survivors = [w["name"] for w in client.scheduler_info()["workers"].values()]
    assert proc.returncode == 0, log.read_text()[-3000:]
    assert in_flight and survivors == ["w1"]
    assert {p: p.stat().st_mtime_ns for p in half_done} == half_done  # resumed: the trials on disk were not rerun
    result = json.loads(stdout.splitlines()[-1])
    assert result["cells"] == len(rows) == 4 and result["errors"] == 0
    assert _numbers(out) == _numbers(tmp_path / "one")
