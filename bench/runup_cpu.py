#!/usr/bin/env python3
"""CPU time of the example's run-up per controller, for one or more ambrotor binaries in one run.

Usage: python3 bench/runup_cpu.py --binary NAME=PATH [--binary NAME=PATH ...]
       [--rotor examples/seed_rotor.toml] [--controllers pid,lqg] [--repeats 3] [--duration D]

For each binary and controller: `PATH simulate ROTOR runup --controller C --quiet --json`
(the whole process: set-up and integration), run `--repeats` times interleaved across the
binaries (so a change of machine load hits them alike). Reported: the median user + system CPU
of the process (`os.wait4`), the median in-process run time (`wall_time_s` of the JSON: the
integration alone), and each binary's ratio to the first. Printed as a table and as JSON.
"""
import argparse
import json
import os
import statistics
import subprocess


def one(path, rotor, controller, duration):
    cmd = [path, "simulate", rotor, "runup", "--controller", controller, "--quiet", "--json"]
    if duration is not None:
        cmd += ["--duration", str(duration)]
    p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
    out = p.stdout.read()
    _, status, ru = os.wait4(p.pid, 0)
    if status != 0:
        raise SystemExit(f"{' '.join(cmd)} failed ({status})")
    run_s = json.loads(out)[controller]["wall_time_s"]
    return ru.ru_utime + ru.ru_stime, run_s


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--binary", action="append", required=True, help="NAME=PATH")
    ap.add_argument("--rotor", default="examples/seed_rotor.toml")
    ap.add_argument("--controllers", default="pid,lqg")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--duration", type=float)
    a = ap.parse_args()
    bins = [b.split("=", 1) for b in a.binary]
    ctrls = a.controllers.split(",")
    res = {(n, c): [] for n, _ in bins for c in ctrls}
    for _ in range(a.repeats):
        for c in ctrls:
            for n, path in bins:
                res[(n, c)].append(one(path, a.rotor, c, a.duration))
    table = []
    print(f"{'binary':<12} {'controller':<10} {'process CPU s':>14} {'run s':>8} {'CPU ratio':>10}")
    for c in ctrls:
        base = statistics.median(v[0] for v in res[(bins[0][0], c)])
        for n, _ in bins:
            cpu = statistics.median(v[0] for v in res[(n, c)])
            run = statistics.median(v[1] for v in res[(n, c)])
            table.append({"binary": n, "controller": c, "process_cpu_s": cpu, "run_s": run,
                          "cpu_ratio_to_first": cpu / base, "samples": res[(n, c)]})
            print(f"{n:<12} {c:<10} {cpu:>14.3f} {run:>8.3f} {cpu / base:>10.3f}")
    print(json.dumps(table, indent=1))


if __name__ == "__main__":
    main()
