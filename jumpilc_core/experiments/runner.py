"""Parallel experiment jobs on Dask (a given cluster or a local one) and the progress lines they print."""

from __future__ import annotations

import logging
import sys
import time
from collections.abc import Callable
from contextlib import contextmanager



log = logging.getLogger("jumpilc.experiments")
"""Progress: one line per trial and per finished run (forwarded from Dask workers to the caller)."""


def show_progress(stream=None) -> None:
    """Print this package's progress lines (``jumpilc.*`` loggers, INFO) to ``stream`` (default stdout), once."""
    root = logging.getLogger("jumpilc")
    if not any(getattr(h, "_jumpilc", False) for h in root.handlers):
        h = logging.StreamHandler(stream or sys.stdout)
        h.setFormatter(logging.Formatter("%(message)s"))
        h._jumpilc = True
        root.addHandler(h)
    root.setLevel(logging.INFO)


def _trial_line(run: str):
    def on_trial(row: dict) -> None:
        stage = row.get("stage")
        log.info(f"{run}: trial {row['k']:2d} stage {stage if stage is not None else '-'}  "
                 f"e_x {row['e_x_cm']:+6.2f} cm  e_z {row['e_z_cm']:+6.2f} cm  e_th {row['e_theta_deg']:+6.2f} deg"
                 f"{'  BAD LANDING' if row.get('bad_landing') else ''}")
    return on_trial


@contextmanager
def dask_client(workers: int = 2, scheduler: str | None = None):
    """A Dask client of the cluster at ``scheduler``, else of a local cluster of ``workers`` single-threaded processes.

    A local cluster is started for the ``with`` block and closed after it.
    """
    from distributed import Client, LocalCluster

    if scheduler:
        with Client(scheduler) as client:
            yield client
        return
    with LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None,
                      silence_logs=40) as cluster, Client(cluster) as client:
        yield client


def run_tasks(fn, jobs: list, workers: int = 2, scheduler: str | None = None,
              on_done: Callable[[int, int, dict], None] | None = None) -> list:
    """``[fn(job) for job in jobs]`` in parallel on Dask: an existing cluster or a local one.

    ``scheduler`` (e.g. ``tcp://host:8786``) uses that cluster; otherwise a local cluster of
    ``workers`` single-threaded processes is started for the call (``workers <= 1``: in this
    process, no Dask). Tasks are pure functions of their job that write their own run folders, so
    a rerun skips what is done. A task whose worker dies is rescheduled by the Dask scheduler on
    another worker (up to its ``distributed.scheduler.allowed-failures`` deaths, default 3) and
    resumes the run folder the dead worker left; a task that raises is rerun once (``retries=1``).
    Results come back in the order of ``jobs``. ``on_done(done, total, result)`` (optional) is called
    in this process after each finished job, in the order they finish (progress reporting).
    """
    jobs = list(jobs)
    if not jobs:
        return []
    t0 = time.perf_counter()
    if scheduler is None and (workers <= 1 or len(jobs) == 1):
        results = []
        for i, j in enumerate(jobs):
            results.append(fn(j))
            log.info(f"[{i + 1}/{len(jobs)} done, {time.perf_counter() - t0:.0f} s]")
            if on_done is not None:
                on_done(i + 1, len(jobs), results[-1])
        return results
    from distributed import as_completed

    with dask_client(workers, scheduler) as client:
        client.forward_logging("jumpilc", level=logging.INFO)  # workers' progress lines reach this process
        futures = client.map(fn, jobs, pure=False, retries=1)
        for i, future in enumerate(as_completed(futures)):
            log.info(f"[{i + 1}/{len(jobs)} done, {time.perf_counter() - t0:.0f} s]")
            if on_done is not None:
                on_done(i + 1, len(jobs), future.result())
        return client.gather(futures)


def _job_logging() -> None:
    logging.getLogger("jumpilc").setLevel(logging.INFO)  # in a Dask worker: lines are forwarded to the caller


