"""Monte Carlo studies of a rotor on Dask (``dask.distributed``).

>>> from ambrotor.sweep import sweep
>>> r = sweep("examples/seed_rotor.toml", {"amb.*.bias_current": "rel_uniform:-0.05:0.05"},
...           samples=200, seed=1, analyses=["stability"], controller="pid")
>>> r.table          # one row per sample: drawn values, verdicts and figures, error
>>> r.summary()      # probabilities with their Wilson intervals, the worst samples
>>> r.save("out/")   # samples.csv (+ samples.parquet with pyarrow), summary.json, figures

Each sample is one call of the Rust extension (``_native.run_sample``): the rotor file's text
with the sample's values set by path (the path grammar: dots, ``[i]``, ``*``, entries of
``[[amb]]``... by ``name``; ``python/src/overrides.rs``), validated as a file (a bad value is
that sample's ``error``: ``file:line:column: `key`: reason``), and the analyses run on it.

By default the study runs on a local cluster in this process (``LocalCluster`` with
``processes=False``: the workers are threads, and the extension releases the GIL while it
computes); ``client=`` or ``scheduler="tcp://host:8786"`` runs it on an existing cluster
(whose workers need this package installed). The table is the same whatever the cluster:
sample ``i`` draws from a generator seeded by ``(seed, i)`` (``_dist.py``).
"""
from __future__ import annotations

import sys
import time
from pathlib import Path
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple, Union

from ._dist import (Choice, Distribution, Normal, RelNormal, RelUniform, Uniform, Varied, draw,
                    expand, parse_distribution)
from ._summary import SweepResult, wilson

__all__ = ["sweep", "SweepResult", "run_one", "Normal", "Uniform", "RelNormal", "RelUniform",
           "Choice", "Distribution", "parse_distribution", "wilson", "ANALYSES", "CONTROLLERS"]

ANALYSES = ("stability", "sensitivity", "api617", "runup")
CONTROLLERS = ("pid", "lq", "lqg")
DEFAULT_SPEEDS_HZ = tuple(10.0 * k for k in range(41))  # 0-400 Hz, 41 speeds (as `design`)
# Tasks per worker of the default batches. The workers take the tasks as they free, so the last
# one leaves the others idle for at most one task: with many small tasks that tail is a small
# share of a worker's time (samples differ in cost, e.g. a run-up with or without contact),
# while Dask's own cost per task stays far below one sample's.
TASKS_PER_WORKER = 64


def run_one(text: str, file: str, overrides: Sequence[Tuple[str, Any]], analyses: Sequence[str],
            controllers: Sequence[str], speeds_hz: Sequence[float]) -> Dict[str, Any]:
    """One sample: its figures, or ``{"error": message}`` if its rotor file or an analysis
    failed (a failed sample is data)."""
    from .. import _native

    try:
        return _native.run_sample(text, list(overrides), list(analyses), list(controllers),
                                  [float(s) for s in speeds_hz], file)
    except (KeyboardInterrupt, SystemExit):
        raise
    except BaseException as e:  # noqa: BLE001 - a Rust panic is a BaseException
        return {"error": f"{type(e).__name__}: {e}"}


def _run_batch(text, file, batch, analyses, controllers, speeds_hz):
    return [(i, run_one(text, file, o, analyses, controllers, speeds_hz)) for i, o in batch]


def _controllers(controller: Union[str, Sequence[str]]) -> List[str]:
    names = list(CONTROLLERS) if controller == "all" else (
        [controller] if isinstance(controller, str) else list(controller))
    bad = [c for c in names if c not in CONTROLLERS]
    if bad or not names:
        raise ValueError(f"controller {controller!r}: expected pid, lq, lqg or all")
    return names


def _analyses(analyses: Union[str, Sequence[str]]) -> List[str]:
    names = [a.strip() for a in analyses.split(",")] if isinstance(analyses, str) else list(analyses)
    bad = [a for a in names if a not in ANALYSES]
    if bad or not names:
        raise ValueError(f"analyses {bad or names!r}: expected some of {', '.join(ANALYSES)}")
    return names


class _Progress:
    """tqdm if installed, else a plain bar on stderr; nothing when off."""

    def __init__(self, total: int, on: bool):
        self.total, self.done, self.on, self.bar = total, 0, on, None
        self.t0 = time.monotonic()
        if on:
            try:
                from tqdm import tqdm
                self.bar = tqdm(total=total, unit="sample", file=sys.stderr)
            except ImportError:
                self._plain()

    def _plain(self):
        n = 30
        k = n * self.done // max(self.total, 1)
        rate = self.done / max(time.monotonic() - self.t0, 1e-9)
        sys.stderr.write(f"\r[{'#' * k}{'.' * (n - k)}] {self.done}/{self.total} samples "
                         f"({rate:.1f}/s)")
        sys.stderr.flush()

    def update(self, n: int):
        self.done += n
        if not self.on:
            return
        if self.bar is not None:
            self.bar.update(n)
        else:
            self._plain()

    def close(self):
        if self.on and self.bar is not None:
            self.bar.close()
        elif self.on:
            sys.stderr.write("\n")


def _client(client, scheduler, workers, processes):
    """The client to use, and what this call made and must close (client, cluster)."""
    from dask.distributed import Client, LocalCluster

    if client is not None:
        return client, []
    if scheduler is not None:
        c = Client(scheduler)
        return c, [c]
    cluster = LocalCluster(n_workers=workers or 1, threads_per_worker=1, processes=processes,
                           dashboard_address=None)
    c = Client(cluster)
    return c, [c, cluster]


def sweep(
    rotor: Union[str, Path],
    vary: Union[Mapping[str, Any], Sequence[Tuple[str, Any]]],
    samples: int,
    seed: int = 0,
    analyses: Union[str, Sequence[str]] = ("stability",),
    controller: Union[str, Sequence[str]] = "pid",
    speeds_hz: Optional[Sequence[float]] = None,
    workers: Optional[int] = None,
    client: Any = None,
    scheduler: Optional[str] = None,
    processes: bool = False,
    batch_size: Optional[int] = None,
    progress: bool = False,
) -> SweepResult:
    """A Monte Carlo study of the rotor file ``rotor``.

    ``vary``: path → distribution (a :class:`Distribution`, its text such as
    ``"rel_normal:0.05"``, or a list of values); a path with ``*`` draws one value per entry.
    ``analyses``: some of ``stability``, ``sensitivity``, ``api617``, ``runup``;
    ``controller``: ``pid``, ``lq``, ``lqg``, ``all`` or a list; ``speeds_hz``: the speeds of
    the closed-loop analysis (default 0-400 Hz, 41). ``workers``: the local cluster's workers
    (default 1; ignored with ``client`` or ``scheduler``); ``processes``: the local workers as
    processes instead of threads. ``batch_size``: samples per Dask task (default: about
    ``TASKS_PER_WORKER`` tasks per worker). ``progress``: a bar on stderr.
    """
    path = Path(rotor)
    text = path.read_text()
    file = str(rotor)
    if int(samples) < 1:
        raise ValueError(f"samples = {samples}: at least 1")
    items = list(vary.items()) if isinstance(vary, Mapping) else list(vary)
    varied = expand(text, file, items)
    ana, ctl = _analyses(analyses), _controllers(controller)
    speeds = list(DEFAULT_SPEEDS_HZ if speeds_hz is None else speeds_hz)
    draws = [draw(varied, seed, i) for i in range(int(samples))]

    t0 = time.monotonic()
    cl, owned = _client(client, scheduler, workers, processes)
    try:
        n_workers = max(1, len(cl.scheduler_info().get("workers", {})) or (workers or 1))
        size = batch_size or max(1, len(draws) // (TASKS_PER_WORKER * n_workers))
        indexed = list(enumerate(draws))
        batches = [indexed[k:k + size] for k in range(0, len(indexed), size)]
        from dask.distributed import as_completed

        futures = [cl.submit(_run_batch, text, file, b, ana, ctl, speeds, pure=False)
                   for b in batches]
        bar = _Progress(len(draws), progress)
        rows: Dict[int, Dict[str, Any]] = {}
        try:
            for f in as_completed(futures):
                res = f.result()
                rows.update(res)
                bar.update(len(res))
        finally:
            bar.close()
    finally:
        for o in owned:
            o.close()
    return SweepResult.build(file, varied, draws, rows, seed=seed, analyses=ana, controllers=ctl,
                             speeds_hz=speeds, wall_s=time.monotonic() - t0)
