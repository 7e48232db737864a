#!/usr/bin/env python3
"""Benchmark harness: ambrotor against its peers (ROSS, scipy, python-control), same run, same files.

For every case the ambrotor side (bench/target/release/ambrotor-bench, one process per timed run)
and each peer (one long-lived process per case, started with --serve so that import and JIT
warm-up happen once and are excluded) are run alternately, N times each. Every side times itself
in-process; the harness also measures ambrotor's whole-process wall time. It prints a table and
writes BENCHMARKS.md at the repository root. Protocol: bench/README.md.
"""
from __future__ import annotations

import argparse
import datetime as dt
import json
import os
import platform
import queue
import shlex
import statistics
import subprocess
import sys
import threading
import time
from pathlib import Path

BENCH = Path(__file__).resolve().parent
ROOT = BENCH.parent
MODELS = BENCH / "models"
PEERS = BENCH / "peers"


def case(cid, kind, model, opts, peers, max_repeat=None, note=""):
    return {"id": cid, "kind": kind, "model": model, "opts": opts, "peers": peers,
            "max_repeat": max_repeat, "note": note}


def ross(script, extra=()):
    return ("ross", script, list(extra))


CAMPBELL_101 = {"--speed-min-hz": 0, "--n-speeds": 101, "--modes": 8}
CASES = [
    case("modal-shaft30", "modal", "shaft30.toml",
         {"--speed-hz": 0, "--modes": 8, "--min-freq-hz": 50}, [ross("ross_modal.py")],
         note="free-free: ROSS path run_modal(sparse=False) (its ARPACK call does not converge)"),
    case("campbell-shaft30", "campbell", "shaft30.toml",
         {**CAMPBELL_101, "--speed-max-hz": 1000, "--min-freq-hz": 50}, [ross("ross_campbell.py")],
         note="free-free; min 50 Hz drops the rigid modes (forward conical one ~ 0.0104 x speed)"),
    case("frf-shaft30", "frf", "shaft30.toml",
         {"--speed-hz": 200, "--freq-min-hz": 10, "--freq-max-hz": 3000, "--n-freq": 1000,
          "--input-z": 0.0, "--output-z": 0.6}, [ross("ross_frf.py")], max_repeat=3,
         note="ROSS inverts the full 186x186 dynamic stiffness per frequency"),
    case("modal-ross_example", "modal", "ross_example.toml",
         {"--speed-hz": 0, "--modes": 8, "--min-freq-hz": 1}, [ross("ross_modal.py")]),
    case("campbell-ross_example", "campbell", "ross_example.toml",
         {**CAMPBELL_101, "--speed-max-hz": 150, "--min-freq-hz": 1}, [ross("ross_campbell.py")]),
    case("frf-ross_example", "frf", "ross_example.toml",
         {"--speed-hz": 50, "--freq-min-hz": 1, "--freq-max-hz": 200, "--n-freq": 1000,
          "--input-z": 0.5, "--output-z": 1.0}, [ross("ross_frf.py")]),
    case("modal-shaft200", "modal", "shaft200.toml",
         {"--speed-hz": 0, "--modes": 8, "--min-freq-hz": 1}, [ross("ross_modal.py")]),
    case("campbell-shaft200", "campbell", "shaft200.toml",
         {**CAMPBELL_101, "--n-speeds": 21, "--speed-max-hz": 200, "--min-freq-hz": 1},
         [ross("ross_campbell.py", ["--dense-ref-speeds", "1"])], max_repeat=2,
         note="heavy for ROSS (about 4 s per speed, its dense reference 23 s): 21 speeds, runs capped at 2"),
    case("care-care36", "care", "care36.json", {},
         [("scipy", "scipy_care.py", []), ("python-control", "control_lqr.py", [])],
         note="care36.json is written by ambrotor (the paper's 36-state augmented system)"),
    case("care-care200", "care", "care200.json", {},
         [("scipy", "scipy_care.py", []), ("python-control", "control_lqr.py", [])],
         note="care200.json from bench/gen_care.py"),
]


def opt_list(opts):
    out = []
    for k, v in opts.items():
        out += [k, repr(v) if isinstance(v, float) else str(v)]
    return out


class Peer:
    """A peer in --serve mode: one process, warm-up done once, one JSON line per 'run'."""

    def __init__(self, cmd, env, log_path, timeout):
        self.cmd, self.timeout = cmd, timeout
        self.log = open(log_path, "w")
        self.proc = subprocess.Popen(cmd, stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                                     stderr=self.log, text=True, env=env, cwd=str(PEERS))
        self.lines: queue.Queue = queue.Queue()
        threading.Thread(target=self._reader, daemon=True).start()
        self.ready = self._read()  # raises on failure

    def _reader(self):
        for line in self.proc.stdout:
            self.lines.put(line)
        self.lines.put(None)

    def _read(self):
        try:
            line = self.lines.get(timeout=self.timeout)
        except queue.Empty:
            raise RuntimeError(f"no answer within {self.timeout} s")
        if line is None:
            self.proc.wait()
            raise RuntimeError(f"exited with {self.proc.returncode}: {tail(self.log.name)}")
        return json.loads(line)

    def run(self):
        self.proc.stdin.write("run\n")
        self.proc.stdin.flush()
        return self._read()

    def close(self):
        try:
            self.proc.stdin.close()
            self.proc.wait(timeout=30)
        except Exception:
            self.proc.kill()
        self.log.close()


def tail(path, n=3):
    try:
        lines = [l.strip() for l in Path(path).read_text(errors="replace").splitlines() if l.strip()]
        lines = [l for l in lines if "REFPROP" not in l.upper()]
        return " | ".join(lines[-n:])
    except OSError:
        return ""


def run_amb(binary, c, model, env, timeout, references=True):
    """One ambrotor-bench process. Returns (json or None, wall_s, status, reason)."""
    cmd = [str(binary), c["kind"], "--model", str(model), "--repeat", "1"] + opt_list(c["opts"])
    if not references:
        cmd.append("--no-references")
    if not Path(binary).exists():
        return None, None, "not run", f"{rel(binary)} not built", cmd
    t0 = time.perf_counter()
    try:
        p = subprocess.run(cmd, capture_output=True, text=True, env=env, timeout=timeout, cwd=str(ROOT))
    except subprocess.TimeoutExpired:
        return None, None, "failed", f"timeout after {timeout} s", cmd
    wall = time.perf_counter() - t0
    if p.returncode != 0:
        err = (p.stderr or "").strip().splitlines()
        last = err[-1] if err else f"exit {p.returncode}"
        if "unknown case" in (p.stderr or "").lower() or "unrecognized subcommand" in (p.stderr or "").lower():
            return None, wall, "not run", f"ambrotor-bench: unknown case '{c['kind']}' ({last})", cmd
        if p.returncode == 3:  # the case exists but the library cannot run it yet
            return None, wall, "not run", f"ambrotor-bench: {last}", cmd
        return None, wall, "failed", f"exit {p.returncode}: {last}", cmd
    try:
        out = json.loads(p.stdout)
    except json.JSONDecodeError as e:
        return None, wall, "failed", f"stdout is not one JSON object ({e})", cmd
    if not out.get("times_s"):
        return None, wall, "failed", "no times_s in its JSON", cmd
    return out, wall, "ok", "", cmd


def run_cli(cli, c, model, env, timeout, out_path):
    """The real CLI's Campbell command, whole process (start-up, reading, model, solve, JSON
    written to a file): its wall time, or None and the reason."""
    o = c["opts"]
    cmd = [str(cli), "campbell", str(model), "--speeds",
           f"{o['--speed-min-hz']}:{o['--speed-max-hz']}:{o['--n-speeds']}",
           "--count", str(o["--modes"]), "--json", "--quiet"]
    if not Path(cli).exists():
        return None, f"{rel(cli)} not built", cmd
    with open(out_path, "w") as f:
        t0 = time.perf_counter()
        try:
            p = subprocess.run(cmd, stdout=f, stderr=subprocess.PIPE, text=True, env=env,
                               timeout=timeout, cwd=str(ROOT))
        except subprocess.TimeoutExpired:
            return None, f"timeout after {timeout} s", cmd
        wall = time.perf_counter() - t0
    if p.returncode != 0:
        err = (p.stderr or "").strip().splitlines()
        return None, f"exit {p.returncode}: {err[-1] if err else ''}", cmd
    return wall, "", cmd


def rel(p):
    try:
        return str(Path(p).resolve().relative_to(ROOT))
    except ValueError:
        return str(p)


def max_rel(a, b):
    import math
    worst = 0.0
    for x, y in zip(a, b):
        if y == 0:
            continue
        worst = max(worst, abs(x - y) / abs(y))
        if math.isnan(x) or math.isnan(y):
            return float("nan")
    return worst


def compare(kind, amb, peer):
    """Accuracy of ambrotor's result against the peer's (text, number)."""
    try:
        ra, rp = amb["result"], peer["result"]
        if kind == "modal":
            fa, fp = ra["frequencies_hz"], rp["frequencies_hz"]
            if len(fa) != len(fp):
                return f"K differs: {len(fa)} vs {len(fp)}", None
            v = max_rel(fa, fp)
            return f"max rel diff of {len(fp)} freq: {v:.2e}", v
        if kind == "campbell":
            fa, fp = ra["frequencies_hz"], rp["frequencies_hz"]
            if len(fa) != len(fp) or any(len(x) != len(y) for x, y in zip(fa, fp)):
                return "shape of frequencies_hz differs", None
            if max_rel(ra["speeds_hz"], rp["speeds_hz"]) > 1e-12:
                return "speeds differ", None
            v = max(max_rel(x, y) for x, y in zip(fa, fp))
            return f"max rel diff, {len(fp)}x{len(fp[0])} freq: {v:.2e}", v
        if kind == "frf":
            ma, mp = ra["magnitude"], rp["magnitude"]
            if len(ma) != len(mp):
                return "length differs", None
            d = sorted(abs(x - y) / abs(y) for x, y in zip(ma, mp) if y != 0)
            return f"|H| rel diff: median {statistics.median(d):.2e}, max {d[-1]:.2e}", d[-1]
        if kind == "care":
            v = abs(ra["x_fro_norm"] - rp["x_fro_norm"]) / abs(rp["x_fro_norm"])
            return (f"rel diff ‖X‖F {v:.2e}; residual amb {ra['residual']:.1e}, "
                    f"{peer['program']} {rp['residual']:.1e}"), v
    except (KeyError, TypeError, ValueError, ZeroDivisionError) as e:
        return f"cannot compare: {type(e).__name__} {e}", None
    return "", None


def med(xs):
    return statistics.median(xs) if xs else None


def fmt_s(x):
    if x is None:
        return "—"
    if x >= 100:
        return f"{x:.0f}"
    if x >= 1:
        return f"{x:.2f}"
    if x >= 1e-3:
        return f"{x * 1e3:.2f} ms"
    return f"{x * 1e6:.1f} µs"


def run_case(c, args, env, log_dir):
    model = MODELS / c["model"]
    n = args.repeat if c["max_repeat"] is None or args.no_cap else min(args.repeat, c["max_repeat"])
    rec = {"case": c, "runs": n, "amb": {"status": "ok", "reason": "", "times": [], "walls": [], "json": None,
                                         "cli_walls": [], "cli_reason": ""},
           "peers": {}}
    if not model.exists():
        rec["amb"].update(status="not run", reason=f"{rel(model)} missing")
        for prog, _, _ in c["peers"]:
            rec["peers"][prog] = {"status": "not run", "reason": f"{rel(model)} missing", "times": []}
        return rec
    peers = {}
    if not args.no_peers:
        for prog, script, extra in c["peers"]:
            cmd = [args.python, str(PEERS / script), "--model", str(model), "--serve"] + opt_list(c["opts"]) + extra
            pr = {"status": "ok", "reason": "", "times": [], "json": None, "cmd": cmd}
            rec["peers"][prog] = pr
            print(f"  starting {prog}: {' '.join(shlex.quote(x) for x in cmd)}", flush=True)
            try:
                peers[prog] = Peer(cmd, env, log_dir / f"{c['id']}-{prog}.log", args.timeout)
                pr["ready"] = peers[prog].ready
            except Exception as e:  # noqa: BLE001 - report, never crash
                pr.update(status="failed", reason=str(e))
    amb = rec["amb"]
    # Modal and Campbell: one process with the untimed references (accuracy), then the timed
    # processes without them, so that the process wall is start-up, reading, warm-up, timed
    # call and output only.
    refs_apart = c["kind"] in ("modal", "campbell")
    ref_json = None
    if refs_apart:
        out, _, status, reason, cmd = run_amb(args.amb_bin, c, model, env, args.timeout)
        if status != "ok":
            amb.update(status=status, reason=reason, cmd=cmd)
        ref_json = out
    for i in range(n):
        if amb["status"] == "ok":
            out, wall, status, reason, cmd = run_amb(args.amb_bin, c, model, env, args.timeout,
                                                     references=not refs_apart)
            amb["cmd"] = cmd
            if status != "ok":
                amb.update(status=status, reason=reason)
            else:
                amb["times"] += out["times_s"]
                amb["walls"].append(wall)
                if ref_json is not None:
                    # The timed run's frequencies, the reference run's accuracy figures.
                    for k in ("dense_reference_max_rel_err", "dense_reference_speeds_hz",
                              "exact_reduction_max_rel_err"):
                        if k in ref_json.get("result", {}):
                            out["result"][k] = ref_json["result"][k]
                    out.setdefault("info", {})["reference_s"] = ref_json.get("info", {}).get("reference_s")
                amb["json"] = out
        if c["kind"] == "campbell" and not amb["cli_reason"]:
            wall, reason, cmd = run_cli(args.amb_cli, c, model, env, args.timeout,
                                        log_dir / f"{c['id']}-cli.json")
            amb["cli_cmd"] = cmd
            if wall is None:
                amb["cli_reason"] = reason
            else:
                amb["cli_walls"].append(wall)
        for prog, p in peers.items():
            pr = rec["peers"][prog]
            if pr["status"] != "ok":
                continue
            try:
                out = p.run()
                pr["times"] += out["times_s"]
                pr["json"] = out
            except Exception as e:  # noqa: BLE001
                pr.update(status="failed", reason=str(e))
        print(f"  round {i + 1}/{n} done", flush=True)
    for p in peers.values():
        p.close()
    return rec


def sh(cmd):
    try:
        return subprocess.run(cmd, capture_output=True, text=True, timeout=30).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return "unavailable"


def machine():
    cpu = "unknown"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    osname = platform.platform()
    try:
        for line in Path("/etc/os-release").read_text().splitlines():
            if line.startswith("PRETTY_NAME="):
                osname = line.split("=", 1)[1].strip('"') + f" (kernel {platform.release()})"
    except OSError:
        pass
    return {"nproc": sh(["nproc"]), "cpu": cpu, "os": osname, "rustc": sh(["rustc", "--version"]),
            "harness_python": platform.python_version(),
            "peer_python": sh([args_python, "-c", "import platform; print(platform.python_version())"]),
            "git": sh(["git", "-C", str(ROOT), "rev-parse", "--short", "HEAD"])}


args_python = sys.executable


def loadavg():
    try:
        return " ".join(Path("/proc/loadavg").read_text().split()[:3])
    except OSError:
        return "unknown"


def rows(records):
    out = []
    for r in records:
        c, amb = r["case"], r["amb"]
        ta, wa, wc = med(amb["times"]), med(amb["walls"]), med(amb.get("cli_walls", []))
        amb_ref = (amb["json"] or {}).get("result", {}).get("dense_reference_max_rel_err") if amb["json"] else None
        for prog, pr in (r["peers"].items() or [("—", {"status": "not run", "reason": "no peer", "times": []})]):
            tp = med(pr["times"])
            ratio = f"{tp / ta:.2f}" if (ta and tp) else "—"
            cli_ratio = f"{tp / wc:.2f}" if (wc and tp) else "—"
            acc = ""
            if amb["json"] and pr.get("json"):
                acc, _ = compare(c["kind"], amb["json"], pr["json"])
            peer_ref = (pr.get("json") or {}).get("result", {}).get("dense_reference_max_rel_err")
            status = []
            if amb["status"] != "ok":
                status.append(f"ambrotor {amb['status']}: {amb['reason']}")
            if pr["status"] != "ok":
                status.append(f"{prog} {pr['status']}: {pr['reason']}")
            ver = (pr.get("json") or pr.get("ready") or {}).get("version", "")
            out.append({
                "case": c["id"], "peer": f"{prog} {ver}".strip(), "runs": r["runs"],
                "amb": fmt_s(ta), "peer_t": fmt_s(tp), "ratio": ratio, "wall": fmt_s(wa),
                "cli": fmt_s(wc) if wc else (amb.get("cli_reason") or "—"), "cli_ratio": cli_ratio,
                "acc": acc or "—",
                "amb_ref": f"{amb_ref:.1e}" if isinstance(amb_ref, (int, float)) else "—",
                "peer_ref": f"{peer_ref:.1e}" if isinstance(peer_ref, (int, float)) else "—",
                "status": "; ".join(status) or "ok",
            })
    return out


HEAD = ["case", "peer", "runs", "ambrotor median", "peer median", "peer/ambrotor",
        "ambrotor process wall (median)", "CLI process wall (median)", "peer / CLI process",
        "ambrotor vs peer", "ambrotor vs dense eig", "peer vs dense eig",
        "status"]
KEYS = ["case", "peer", "runs", "amb", "peer_t", "ratio", "wall", "cli", "cli_ratio", "acc", "amb_ref", "peer_ref", "status"]


def md_table(rs):
    lines = ["| " + " | ".join(HEAD) + " |", "|" + "---|" * len(HEAD)]
    for r in rs:
        lines.append("| " + " | ".join(str(r[k]).replace("|", "/") for k in KEYS) + " |")
    return "\n".join(lines)


def write_md(path, records, mach, argv, load0, load1, started, env_threads):
    rs = rows(records)
    versions = {}
    methods = []
    for r in records:
        for prog, pr in r["peers"].items():
            j = pr.get("json") or pr.get("ready")
            if j:
                versions.update(j.get("versions", {}))
                info = j.get("info", {})
                extra = ", ".join(f"{k} {v:.2f} s" for k, v in info.items() if isinstance(v, (int, float)))
                methods.append(f"- `{r['case']['id']}` {prog}: {j.get('method', '')}"
                               f" (excluded: {j.get('excluded', '?')}; {extra})")
            fb = ((pr.get("json") or {}).get("result") or {}).get("ross_arpack_fallbacks")
            if fb:
                methods.append(f"- `{r['case']['id']}` {prog}: ARPACK failed and ROSS fell back to the dense "
                               f"eig in {fb} call(s) of the last timed run")
        aj = r["amb"]["json"]
        if aj:
            info = aj.get("info", {})
            extra = "".join(f"; {k} {v:.2f} s" for k, v in info.items() if isinstance(v, (int, float)))
            methods.append(f"- `{r['case']['id']}` ambrotor {aj.get('version', '')}: {aj.get('method', '')}"
                           f" (excluded: {aj.get('excluded', '?')}{extra}; threads {aj.get('threads', '?')})")
        if r["case"]["note"]:
            methods.append(f"- `{r['case']['id']}` note: {r['case']['note']}")
    ver = ", ".join(f"{k} {v}" for k, v in sorted(versions.items()))
    text = f"""# Benchmarks

Written by `bench/harness.py` (see `bench/README.md` for the protocol). Ratios are only valid
within this one run: both sides ran alternately on the same machine, in the same minutes.

- date: {started}
- command: `{argv}`
- machine: {mach['nproc']} cores (`nproc`), {mach['cpu']}; {mach['os']}
- load average (1/5/15 min) at start: {load0}; at end: {load1} (the machine is shared)
- threads: {env_threads} for both sides (RAYON_NUM_THREADS, OPENBLAS_NUM_THREADS, OMP_NUM_THREADS, MKL_NUM_THREADS)
- rustc: {mach['rustc']}; ambrotor commit: {mach['git']}
- peers: Python {mach['peer_python']}; {ver or 'no peer ran'}
- harness Python: {mach['harness_python']}

Times are medians of in-process timings: each side times only the computation, after one
untimed warm-up call (peers: also after their import; ROSS's import, 6-8 s, and its first call,
numba JIT, 6-8 s, are excluded). "ambrotor process wall" is the harness's clock around one whole
`ambrotor-bench` process (start-up, reading the model, warm-up call, timed call, output; for
modal and Campbell cases the untimed accuracy references run in a separate process).
"CLI process wall" (Campbell cases) is the harness's clock around the real command line,
`ambrotor campbell MODEL --speeds MIN:MAX:S --count K --json --quiet` with its JSON written to a
file: process start, reading and parsing the rotor file, FE assembly, reduction, the solve of
every speed, branch tracking, critical speeds and output, no warm-up; "peer / CLI process"
divides the peer's in-process median by it (the peer's import and first call excluded).
"peer/ambrotor" > 1 means ambrotor is faster. Accuracy columns: relative differences.

{md_table(rs)}

## Methods and notes
{chr(10).join(methods) or '- none ran'}
"""
    Path(path).write_text(text)


def main():
    global args_python
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--repeat", type=int, default=5, help="timed runs per side and case (rounds)")
    ap.add_argument("--cases", default="all", help="comma-separated case ids or kinds (e.g. campbell,care-care200)")
    ap.add_argument("--python", default=sys.executable, help="Python of the peers' venv")
    ap.add_argument("--amb-bin", default=str(BENCH / "target" / "release" / "ambrotor-bench"))
    ap.add_argument("--amb-cli", default=str(Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))
                                             / "release" / "ambrotor"),
                    help="the ambrotor CLI, timed as a whole process for the Campbell cases")
    ap.add_argument("--threads", type=int, default=1,
                    help="threads for both sides (default 1: the 2 cores are shared; BLAS threads thrash under load)")
    ap.add_argument("--timeout", type=float, default=1800.0, help="seconds per call")
    ap.add_argument("--no-cap", action="store_true", help="ignore the per-case run caps of heavy cases")
    ap.add_argument("--no-peers", action="store_true", help="ambrotor side only")
    ap.add_argument("--out", default=str(ROOT / "BENCHMARKS.md"))
    ap.add_argument("--raw", default=os.environ.get("BENCH_RAW", "/tmp/ambrotor-bench/raw.json"),
                    help="all JSON answers and logs go here (outside the repo)")
    ap.add_argument("--list", action="store_true", help="list the cases and exit")
    args = ap.parse_args()
    args_python = args.python
    if args.list:
        for c in CASES:
            print(f"{c['id']:24s} {c['kind']:9s} {c['model']:18s} {' '.join(opt_list(c['opts']))}")
        return 0
    want = None if args.cases == "all" else set(args.cases.split(","))
    cases = [c for c in CASES if want is None or c["id"] in want or c["kind"] in want]
    if not cases:
        print(f"no case matches {args.cases}; see --list", file=sys.stderr)
        return 2
    env = dict(os.environ)
    for k in ("RAYON_NUM_THREADS", "OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS", "NUMBA_NUM_THREADS"):
        env[k] = str(args.threads)
    env["PYTHONUNBUFFERED"] = "1"
    raw = Path(args.raw)
    raw.parent.mkdir(parents=True, exist_ok=True)
    started = dt.datetime.now(dt.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    argv = " ".join(shlex.quote(x) for x in [rel(sys.argv[0])] + sys.argv[1:])
    if os.environ.get("BENCH_COMMAND"):
        argv = os.environ["BENCH_COMMAND"]
    load0 = loadavg()
    records = []
    for c in cases:
        print(f"case {c['id']}", flush=True)
        try:
            records.append(run_case(c, args, env, raw.parent))
        except Exception as e:  # noqa: BLE001 - a broken case must not stop the others
            records.append({"case": c, "runs": 0, "amb": {"status": "failed", "reason": f"harness: {e}",
                                                          "times": [], "walls": [], "json": None}, "peers": {}})
    load1 = loadavg()
    mach = machine()
    raw.write_text(json.dumps({"machine": mach, "records": records}, indent=1, default=str))
    rs = rows(records)
    widths = {k: max(len(h), *(len(str(r[k])) for r in rs)) for k, h in zip(KEYS, HEAD)}
    print()
    print("  ".join(h.ljust(widths[k]) for k, h in zip(KEYS, HEAD)))
    for r in rs:
        print("  ".join(str(r[k]).ljust(widths[k]) for k in KEYS))
    write_md(args.out, records, mach, argv, load0, load1, started, args.threads)
    print(f"\nwrote {rel(args.out)}; raw answers and peer logs in {raw.parent}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
