#!/usr/bin/env python3
"""CPU time of the example's run-up per controller, for one or more ambrotor binaries in one run.

Usage: python3 bench/runup_cpu.py --binary NAME=PATH [--binary NAME=PATH ...]
       [--rotor examples/seed_rotor.toml] [--controllers pid,lqg] [--repeats 3] [--duration D]

For each binary and controller: `PATH simulate ROTOR runup --controller C --quiet --json`
(the whole process: set-up and integration), run `--repeats` times interleaved across the
binaries (so a change of machine load hits them alike). Reported: the median user + system CPU
of the process (`os.wait4`), the median in-process run time (`wall_time_s` of the JSON: the
integration alone), and each binary's ratio to the first. Printed as a table and as JSON.

With `--peers`, in the same run and interleaved with the binaries: the linear sampled loop of the
same rotor and controller at one constant speed (`--peer-speed`, Hz; `bench/linear_loop.py`) for
as many samples as the run-up, stepped by a numpy loop and by `scipy.signal.dlsim` (CPU time of
this process), and the ratio of each binary's process CPU to them.
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time


def one(path, rotor, controller, duration):
    cmd = [path, "simulate", rotor, "runup", "--controller", controller, "--quiet", "--json"]
    if duration is not None:
        cmd += ["--duration", str(duration)]
    p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
    out = p.stdout.read()
    _, status, ru = os.wait4(p.pid, 0)
    if status != 0:
        raise SystemExit(f"{' '.join(cmd)} failed ({status})")
    d = json.loads(out)
    return ru.ru_utime + ru.ru_stime, d[controller]["wall_time_s"], d["steps"]


def peer_times(loop, steps):
    """CPU seconds of the numpy loop and of dlsim for `steps` samples of `loop`."""
    import linear_loop as ll

    t0 = time.process_time()
    ll.numpy_loop(loop, steps)
    t1 = time.process_time()
    ll.dlsim_loop(loop, steps)
    return t1 - t0, time.process_time() - t1


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--binary", action="append", required=True, help="NAME=PATH")
    ap.add_argument("--rotor", default="examples/seed_rotor.toml")
    ap.add_argument("--controllers", default="pid,lqg")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--duration", type=float)
    ap.add_argument("--peers", action="store_true", help="numpy loop and dlsim of the linear loop")
    ap.add_argument("--peer-speed", type=float, default=30.0)
    a = ap.parse_args()
    bins = [b.split("=", 1) for b in a.binary]
    ctrls = a.controllers.split(",")
    res = {(n, c): [] for n, _ in bins for c in ctrls}
    peers = {c: [] for c in ctrls}
    loops = {}
    if a.peers:
        sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
        import linear_loop as ll

        tmp = tempfile.mkdtemp()
        loops = {c: ll.build(bins[0][1], a.rotor, a.peer_speed, c, tmp) for c in ctrls}
    for _ in range(a.repeats):
        for c in ctrls:
            for n, path in bins:
                res[(n, c)].append(one(path, a.rotor, c, a.duration))
            if a.peers:
                peers[c].append(peer_times(loops[c], res[(bins[0][0], c)][-1][2]))
    table = []
    print(f"{'binary':<12} {'controller':<10} {'process CPU s':>14} {'run s':>8} {'CPU ratio':>10}"
          + (f" {'numpy s':>8} {'dlsim s':>8} {'/numpy':>7} {'/dlsim':>7}" if a.peers else ""))
    for c in ctrls:
        base = statistics.median(v[0] for v in res[(bins[0][0], c)])
        py = [statistics.median(p[i] for p in peers[c]) for i in (0, 1)] if a.peers else None
        for n, _ in bins:
            cpu = statistics.median(v[0] for v in res[(n, c)])
            run = statistics.median(v[1] for v in res[(n, c)])
            row = {"binary": n, "controller": c, "process_cpu_s": cpu, "run_s": run,
                   "cpu_ratio_to_first": cpu / base, "samples": res[(n, c)]}
            line = f"{n:<12} {c:<10} {cpu:>14.3f} {run:>8.3f} {cpu / base:>10.3f}"
            if py:
                row.update({"numpy_loop_cpu_s": py[0], "dlsim_cpu_s": py[1], "peer_samples": peers[c],
                            "peer_speed_hz": a.peer_speed,
                            "cpu_ratio_to_numpy": cpu / py[0], "cpu_ratio_to_dlsim": cpu / py[1]})
                line += f" {py[0]:>8.3f} {py[1]:>8.3f} {cpu / py[0]:>7.2f} {cpu / py[1]:>7.2f}"
            table.append(row)
            print(line)
    print(json.dumps(table, indent=1))


if __name__ == "__main__":
    main()
