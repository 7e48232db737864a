#!/usr/bin/env python3
"""Monte Carlo studies on Dask (ambrotor.sweep): per-sample overhead of Dask against a plain loop
of the same samples, the speed-up of 2 local workers over 1, and the per-sample cost of design +
run-up on the example (for extrapolation to 1000 samples).

    python python/bench/sweep_overhead.py [--samples 200] [--repeat 3] [--full 2] [--runup N]
    python python/bench/sweep_overhead.py --overhead N [--repeat R] [--analyses stability]

(from the repository root, with the package and dask distributed pandas installed). Study:
examples/seed_rotor.toml, ``amb.*.bias_current`` rel_uniform ±5 %, seed 1. Stability of the PID
alone over 41 speeds (0-400 Hz) for the overhead and the speed-up; ``--full`` samples of
stability + sensitivity + api617 + runup, all controllers, on 1 worker for the full cost.
Wall times, medians of --repeat runs; the cluster start is timed apart (it is paid once per
study). CPU: this process's (the workers are threads in it).

``--overhead N``: Dask's cost per sample against a plain loop, the cluster start left out. One
local cluster (1 worker, a thread) is started once; then, ``--repeat`` times and alternating,
the same N samples run through a plain Python loop over the same Rust call
(``_native.run_sample`` via ``run_one``) and through ``sweep(..., client=)`` on that cluster,
with the default batches and with one sample per task. Per repeat the overhead per sample is
``(T_sweep − T_loop) / N``, in wall time and in this process's CPU time (the worker is a
thread in it: Dask's own work, scheduling and serialising, is counted, and the CPU time is far
less sensitive to the machine's load than the wall time); printed: its median over the repeats,
in ms and as a fraction of the loop's median time per sample (each sample timed in the loop).
"""
import argparse
import os
import statistics
import time
from pathlib import Path

from ambrotor.sweep import DEFAULT_SPEEDS_HZ, run_one, sweep
from ambrotor.sweep._dist import draw, expand

ROOT = Path(__file__).resolve().parents[2]
SEED = ROOT / "examples" / "seed_rotor.toml"
VARY = {"amb.*.bias_current": "rel_uniform:-0.05:0.05"}


def plain_loop(n, analyses, controllers):
    text = SEED.read_text()
    varied = expand(text, str(SEED), list(VARY.items()))
    rows = [run_one(text, str(SEED), draw(varied, 1, i), analyses, controllers, DEFAULT_SPEEDS_HZ)
            for i in range(n)]
    assert all("error" not in r for r in rows)
    return rows


def timed(f, repeat):
    walls, cpus = [], []
    for _ in range(repeat):
        w, c = time.perf_counter(), time.process_time()
        f()
        walls.append(time.perf_counter() - w)
        cpus.append(time.process_time() - c)
    return statistics.median(walls), statistics.median(cpus)


def cluster_start(repeat):
    from dask.distributed import Client, LocalCluster

    def start():
        with LocalCluster(n_workers=2, threads_per_worker=1, processes=False,
                          dashboard_address=None) as c, Client(c):
            pass
    return timed(start, repeat)


def runup_speedup(n):
    """Design verdicts + PID run-up: plain loop, 1 worker, 2 workers (one run each)."""
    study = (["stability", "runup"], ["pid"])
    sweep(SEED, VARY, 1, seed=1, workers=1)  # imports dask.distributed, warms the extension
    loop = timed(lambda: plain_loop(n, *study), 1)
    kw = dict(analyses=study[0], controller=study[1])
    one = timed(lambda: sweep(SEED, VARY, n, seed=1, workers=1, **kw), 1)
    print(f"  (load average after 1 worker: {os.getloadavg()})")
    two = timed(lambda: sweep(SEED, VARY, n, seed=1, workers=2, **kw), 1)
    print(f"design verdicts + PID run-up, {n} samples, wall / CPU [s]:")
    for name, (w, c) in [("plain loop", loop), ("sweep, 1 worker", one),
                         ("sweep, 2 workers", two)]:
        print(f"  {name:20s} {w:8.2f} {c:8.2f}   per sample {w / n:6.2f} s wall {c / n:6.2f} s CPU")
    print(f"  Dask against the plain loop, 1 worker: {1e3 * (one[0] - loop[0]) / n:.1f} ms wall "
          f"per sample; speed-up 2 workers / 1 worker: {one[0] / two[0]:.2f}x; 1000 samples on "
          f"2 workers: {1000 * two[0] / n / 3600:.2f} h at this load")


def overhead(n, repeat, analyses):
    """Dask's cost per sample against the plain loop (module doc, ``--overhead``)."""
    from dask.distributed import Client, LocalCluster

    study = (analyses, ["pid"])
    text = SEED.read_text()
    varied = expand(text, str(SEED), list(VARY.items()))
    draws = [draw(varied, 1, i) for i in range(n)]
    per_sample = []

    def loop():
        for d in draws:
            t, c = time.perf_counter(), time.process_time()
            r = run_one(text, str(SEED), d, *study, DEFAULT_SPEEDS_HZ)
            per_sample.append((time.perf_counter() - t, time.process_time() - c))
            assert "error" not in r, r

    rows = {"loop": [], "sweep": [], "sweep, 1 sample per task": []}
    with LocalCluster(n_workers=1, threads_per_worker=1, processes=False,
                      dashboard_address=None) as cluster, Client(cluster) as c:
        kw = dict(analyses=study[0], controller=study[1], client=c)
        sweep(SEED, VARY, 2, seed=1, **kw)  # warms the worker and the extension
        for _ in range(repeat):
            rows["loop"].append(timed(loop, 1))
            rows["sweep"].append(timed(lambda: sweep(SEED, VARY, n, seed=1, **kw), 1))
            rows["sweep, 1 sample per task"].append(
                timed(lambda: sweep(SEED, VARY, n, seed=1, batch_size=1, **kw), 1))
    sample = [statistics.median(p[i] for p in per_sample) for i in (0, 1)]
    print(f"{'+'.join(analyses)} (PID), {n} samples, {repeat} repeats, 1 local worker (thread), "
          f"cluster start excluded; one sample in the loop, median: {1e3 * sample[0]:.2f} ms "
          f"wall, {1e3 * sample[1]:.2f} ms CPU")
    for name, runs in rows.items():
        print(f"  {name:28s} median wall {statistics.median(r[0] for r in runs):8.3f} s, CPU "
              f"{statistics.median(r[1] for r in runs):8.3f} s  (wall "
              f"{', '.join(f'{r[0]:.3f}' for r in runs)}; CPU "
              f"{', '.join(f'{r[1]:.3f}' for r in runs)})")
    for name in ("sweep", "sweep, 1 sample per task"):
        for i, what in ((0, "wall"), (1, "CPU")):
            over = statistics.median((s[i] - lo[i]) / n for s, lo in zip(rows[name], rows["loop"]))
            print(f"  overhead per sample, {name:26s} {what:4s} median {1e3 * over:7.3f} ms = "
                  f"{over / sample[i]:+.4f} of a sample")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--samples", type=int, default=200)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--full", type=int, default=2)
    ap.add_argument("--runup", type=int, default=0)
    ap.add_argument("--overhead", type=int, default=0)
    ap.add_argument("--analyses", default="stability")
    a = ap.parse_args()
    n = a.samples
    print(f"load average at start: {os.getloadavg()}")
    if a.overhead:
        overhead(a.overhead, a.repeat, a.analyses.split(","))
        print(f"load average at end: {os.getloadavg()}")
        return
    if a.runup:
        runup_speedup(a.runup)
        print(f"load average at end: {os.getloadavg()}")
        return
    stab = (["stability"], ["pid"])
    sweep(SEED, VARY, 1, seed=1, workers=1)  # imports dask.distributed, warms the extension
    fixed = timed(lambda: sweep(SEED, VARY, 1, seed=1, workers=1), a.repeat)
    loop1 = timed(lambda: plain_loop(1, *stab), a.repeat)
    loop = timed(lambda: plain_loop(n, *stab), a.repeat)
    one = timed(lambda: sweep(SEED, VARY, n, seed=1, workers=1), a.repeat)
    one_b1 = timed(lambda: sweep(SEED, VARY, n, seed=1, workers=1, batch_size=1), a.repeat)
    two = timed(lambda: sweep(SEED, VARY, n, seed=1, workers=2), a.repeat)
    start = cluster_start(a.repeat)
    print(f"stability (PID), {n} samples, wall / CPU [s], medians of {a.repeat}:")
    for name, (w, c) in [("plain loop", loop), ("sweep of 1 sample (fixed cost)", fixed),
                         ("sweep, 1 worker", one),
                         ("sweep, 1 worker, 1 sample per task", one_b1),
                         ("sweep, 2 workers", two), ("local cluster start + stop (2 workers)", start)]:
        print(f"  {name:40s} {w:8.3f} {c:8.3f}   per sample {1e3 * w / n:7.2f} ms")
    base = fixed[0] - loop1[0]  # cluster start, client, closing: once per study
    print(f"  Dask fixed cost per study: {base:.3f} s; overhead per sample beyond it (1 worker, "
          f"default batches): {1e3 * (one[0] - base - loop[0]) / n:.2f} ms; 1 sample per task: "
          f"{1e3 * (one_b1[0] - base - loop[0]) / n:.2f} ms")
    print(f"  speed-up 2 workers / 1 worker: {one[0] / two[0]:.2f}x")
    if a.full:
        full = (["stability", "sensitivity", "api617", "runup"], ["pid", "lq", "lqg"])
        w, c = timed(lambda: sweep(SEED, VARY, a.full, seed=1, workers=1, analyses=full[0],
                                   controller=full[1]), 1)
        print(f"design + sensitivity + API 617 + run-up (PID, LQ, LQG), {a.full} samples on 1 "
              f"worker: wall {w:.1f} s, CPU {c:.1f} s, per sample {w / a.full:.1f} s wall, "
              f"{c / a.full:.1f} s CPU; 1000 samples: {1000 * c / a.full / 3600:.2f} h CPU")
    print(f"load average at end: {os.getloadavg()}")


if __name__ == "__main__":
    main()
