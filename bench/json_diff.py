#!/usr/bin/env python3
"""Walk two JSON trees (e.g. `ambrotor design --json --quiet` before and after a change) and
report every difference: a differing structure, string, bool or null, and every number that is
not bit-identical with its relative change |a - b| / max(|a|, |b|). Prints the largest relative
change and exits 1 when the structure or any non-number differs, or a relative change exceeds
--tol.

    python3 bench/json_diff.py BEFORE.json AFTER.json [--tol 1e-9] [--skip wall_time_s]
"""
import argparse
import json
import math
import sys


def walk(a, b, path, out, skip):
    if isinstance(a, dict) and isinstance(b, dict):
        if set(a) != set(b):
            out["structure"].append(f"{path}: keys {sorted(set(a) ^ set(b))}")
        for k in a:
            if k in b and k not in skip:
                walk(a[k], b[k], f"{path}/{k}", out, skip)
    elif isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            out["structure"].append(f"{path}: length {len(a)} vs {len(b)}")
        for i, (x, y) in enumerate(zip(a, b)):
            walk(x, y, f"{path}[{i}]", out, skip)
    elif (isinstance(a, (int, float)) and not isinstance(a, bool)
          and isinstance(b, (int, float)) and not isinstance(b, bool)):
        out["numbers"] += 1
        if a != b:
            if math.isnan(a) and math.isnan(b):
                return
            rel = abs(a - b) / max(abs(a), abs(b))
            out["changed"].append((rel, path, a, b))
    elif a != b:
        out["other"].append(f"{path}: {a!r} vs {b!r}")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("before")
    ap.add_argument("after")
    ap.add_argument("--tol", type=float, default=1e-9)
    ap.add_argument("--skip", action="append", default=["wall_time_s"])
    args = ap.parse_args()
    a, b = (json.load(open(p)) for p in (args.before, args.after))
    out = {"structure": [], "other": [], "changed": [], "numbers": 0}
    walk(a, b, "", out, set(args.skip))
    for s in out["structure"] + out["other"]:
        print("DIFF", s)
    out["changed"].sort(reverse=True)
    for rel, path, x, y in out["changed"][:10]:
        print(f"CHANGED {rel:.3e} {path}: {x!r} -> {y!r}")
    worst = out["changed"][0][0] if out["changed"] else 0.0
    print(f"{args.before} vs {args.after}: {out['numbers']} numbers, "
          f"{len(out['changed'])} not bit-identical, largest relative change {worst:.3e}, "
          f"{len(out['structure']) + len(out['other'])} other differences")
    bad = out["structure"] or out["other"] or worst > args.tol
    sys.exit(1 if bad else 0)


if __name__ == "__main__":
    main()
