"""``sweep(scheduler="tcp://...")`` on a cluster started apart from the study, as a user starts
one: a ``dask scheduler`` and a ``dask worker`` process on the loopback (the commands' modules,
run by this interpreter), the address read from the scheduler's file. The study's table equals
the one of the default in-process cluster bit for bit, and the samples ran in the worker's
process, not in this one."""
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import pytest

pytest.importorskip("distributed")
from ambrotor.sweep import sweep  # noqa: E402

HERE = Path(__file__).resolve().parent
RIGID = HERE / "data" / "rigid_pd.toml"
VARY = [("amb.*.negative_stiffness", "uniform:1e5:3e5"), ("controller.kp", "rel_uniform:-0.1:0.1")]


def _start(args, log):
    return subprocess.Popen([sys.executable, "-m", *args], stdout=log, stderr=subprocess.STDOUT,
                            start_new_session=True)


def _stop(p):
    if p.poll() is None:
        os.killpg(p.pid, signal.SIGTERM)
        try:
            p.wait(timeout=20)
        except subprocess.TimeoutExpired:
            os.killpg(p.pid, signal.SIGKILL)
            p.wait()


def test_a_separately_started_scheduler_and_worker_give_the_same_table(tmp_path):
    from dask.distributed import Client

    file = tmp_path / "scheduler.json"
    log = open(tmp_path / "dask.log", "w")
    scheduler = _start(["distributed.cli.dask_scheduler", "--host", "127.0.0.1", "--port", "0",
                        "--no-dashboard", "--scheduler-file", str(file)], log)
    worker = None
    try:
        t0 = time.monotonic()
        while not file.exists() and time.monotonic() - t0 < 60:
            time.sleep(0.2)
        assert file.exists(), (tmp_path / "dask.log").read_text()
        address = json.loads(file.read_text())["address"]
        assert address.startswith("tcp://127.0.0.1:")
        worker = _start(["distributed.cli.dask_worker", address, "--nthreads", "1",
                         "--nworkers", "1", "--no-dashboard"], log)
        with Client(address, timeout=60) as c:
            c.wait_for_workers(1, timeout=60)
            pids = set(c.run(os.getpid).values())
        assert pids and os.getpid() not in pids  # the worker is its own process
        remote = sweep(RIGID, VARY, samples=12, seed=5, speeds_hz=[0.0, 100.0], scheduler=address)
        with Client(address, timeout=60) as c:
            ran = c.run_on_scheduler(lambda dask_scheduler: {
                k: dict(p.all_durations) for k, p in dask_scheduler.task_prefixes.items()})
        # The study's tasks (`_run_batch`, its prefix without the underscore) computed there.
        assert ran.get("run_batch", {}).get("compute", 0.0) > 0.0, ran
        local = sweep(RIGID, VARY, samples=12, seed=5, speeds_hz=[0.0, 100.0], workers=1)
        pd.testing.assert_frame_equal(local.table, remote.table, check_exact=True)
        assert remote.table["error"].isna().all()
    finally:
        for p in (worker, scheduler):
            if p is not None:
                _stop(p)
        log.close()
