#!/usr/bin/env python3
"""Where the wall time of a 2-worker sweep goes, and the lead's low-load study in one command.

    python python/bench/sweep_wall.py --probe 12
    python python/bench/sweep_wall.py --speedup 40 --study 1000 --out /tmp/sweep1000

(from the repository root, with the package and dask distributed pandas installed). Study:
examples/seed_rotor.toml, ``amb.*.bias_current`` rel_uniform ±5 %, seed 1, design verdicts +
PID run-up (the sweep benchmark of BENCHMARKS.md).

``--probe N`` measures, without Dask, what bounds the speed-up of 2 workers over 1:

- each sample's own cost (``run_one`` in a loop, wall and the process's CPU), the first one
  apart (the warm-up a worker pays once);
- the imbalance: the makespan of those costs on 2 workers when each takes the next task as it
  frees (what ``as_completed`` over the sweep's tasks does), for one sample per task and for
  the sweep's default batches; ``total / makespan`` is the speed-up the task sizes allow;
- the GIL: one sample in a thread beside a pure-Python counting thread, both on the CPU.
  While the sample holds the GIL the counter cannot run, so the counter's CPU over the
  sample's is the share of the call that released the GIL (about 1 when released throughout,
  0 when held). Rayon is limited to one thread for this part so that the sample is one thread.

``--speedup N`` runs N samples on 1 and on 2 local workers (wall, CPU, ratio); ``--study M``
then runs the M-sample study on 2 workers and saves its table, summary and figures to
``--out``. Expected at low load (a sample about 4.5 s of CPU): 1.5 N × 4.5 s for the speed-up
and M × 2.3 s for the study, i.e. about 4.5 min + 38 min for ``--speedup 40 --study 1000``.
"""
import argparse
import heapq
import os
import subprocess
import sys
import threading
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
SEED = ROOT / "examples" / "seed_rotor.toml"
VARY = {"amb.*.bias_current": "rel_uniform:-0.05:0.05"}
STUDY = dict(analyses=["stability", "runup"], controller=["pid"])


def samples(n):
    from ambrotor.sweep import DEFAULT_SPEEDS_HZ, run_one
    from ambrotor.sweep._dist import draw, expand

    text = SEED.read_text()
    varied = expand(text, str(SEED), list(VARY.items()))
    return [lambda i=i: run_one(text, str(SEED), draw(varied, 1, i), STUDY["analyses"],
                                STUDY["controller"], DEFAULT_SPEEDS_HZ) for i in range(n)]


def makespan(costs, workers, size):
    """Greedy list scheduling of the tasks (batches of `size` in order) on `workers`."""
    tasks = [sum(costs[k:k + size]) for k in range(0, len(costs), size)]
    free = [0.0] * workers
    for t in tasks:
        heapq.heappush(free, heapq.heappop(free) + t)
    return max(free)


def costs(n):
    out = []
    for f in samples(n):
        w, c = time.perf_counter(), time.process_time()
        row = f()
        assert "error" not in row, row
        out.append((time.perf_counter() - w, time.process_time() - c))
    return out


def gil_share():
    """The sample's CPU and the counter thread's CPU while the sample runs (module doc)."""
    f = samples(1)[0]
    done = threading.Event()
    counter = {}

    def count():
        c, k = time.thread_time(), 0
        while not done.is_set():
            k += 1
        counter["cpu"] = time.thread_time() - c

    def sample():
        c = time.thread_time()
        f()
        counter["sample"] = time.thread_time() - c
        done.set()

    threads = [threading.Thread(target=count), threading.Thread(target=sample)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    return counter["sample"], counter["cpu"]


def probe(n):
    print(f"load average at start: {os.getloadavg()}")
    cs = costs(n)
    cpu = [c for _, c in cs]
    print(f"{n} samples, one after the other: wall {sum(w for w, _ in cs):.2f} s, CPU "
          f"{sum(cpu):.2f} s")
    print(f"  first sample {cs[0][1]:.2f} s CPU, the others {min(cpu[1:]):.2f}-"
          f"{max(cpu[1:]):.2f} s (median {sorted(cpu[1:])[len(cpu) // 2 - 1]:.2f} s)")
    for size, label in [(1, "1 sample per task"), (max(1, n // 8), "default batches")]:
        span = makespan(cpu, 2, size)
        print(f"  2 workers, {label} (size {size}): makespan {span:.2f} s of {sum(cpu):.2f} s, "
              f"speed-up the task sizes allow {sum(cpu) / span:.3f}x")
    env = dict(os.environ, RAYON_NUM_THREADS="1")
    out = subprocess.run([sys.executable, __file__, "--gil"], env=env, capture_output=True,
                         text=True, check=True).stdout.split()
    s, c = float(out[0]), float(out[1])
    print(f"  GIL: sample {s:.2f} s CPU, counter beside it {c:.2f} s CPU: share of the call "
          f"with the GIL released {c / s:.3f}")
    print(f"load average at end: {os.getloadavg()}")


def speedup_and_study(n, m, out):
    from ambrotor.sweep import sweep

    print(f"load average at start: {os.getloadavg()}")
    sweep(SEED, VARY, 1, seed=1, workers=1)  # imports dask.distributed, warms the extension
    res = {}
    for w in (1, 2) if n else ():
        t, c = time.perf_counter(), time.process_time()
        sweep(SEED, VARY, n, seed=1, workers=w, **STUDY)
        res[w] = (time.perf_counter() - t, time.process_time() - c)
        print(f"  {n} samples on {w} worker(s): wall {res[w][0]:.2f} s, CPU {res[w][1]:.2f} s "
              f"(load average {os.getloadavg()[0]:.2f})")
    if n:
        print(f"  speed-up 2 workers / 1 worker: {res[1][0] / res[2][0]:.3f}x")
    if m:
        t = time.perf_counter()
        r = sweep(SEED, VARY, m, seed=1, workers=2, progress=True, **STUDY)
        wall = time.perf_counter() - t
        files = r.save(Path(out))
        print(f"  {m}-sample study on 2 workers: wall {wall:.1f} s ({wall / 3600:.2f} h), "
              f"{len(files)} files in {out}")
    print(f"load average at end: {os.getloadavg()}")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--probe", type=int, default=0)
    ap.add_argument("--speedup", type=int, default=0)
    ap.add_argument("--study", type=int, default=0)
    ap.add_argument("--out", default="/tmp/ambrotor-sweep-study")
    ap.add_argument("--gil", action="store_true", help=argparse.SUPPRESS)
    a = ap.parse_args()
    if a.gil:
        s, c = gil_share()
        print(s, c)
    elif a.probe:
        probe(a.probe)
    else:
        speedup_and_study(a.speedup, a.study, a.out)


if __name__ == "__main__":
    main()
