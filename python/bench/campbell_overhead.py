#!/usr/bin/env python3
"""Python call overhead of ambrotor.Rotor.campbell: the same Campbell call from
Python and from Rust (campbell-timing), and ROSS's run_campbell on the same rotor.

    python python/bench/campbell_overhead.py [--repeat 5]   (from the repository root)

The rotor is ROSS's rotor_example(), from the fixture ROSS saved (tests/fixtures/ross); ambrotor
reads it with from_ross (Python) and from the file `ambrotor import-ross` writes (Rust): the same
spec. 101 speeds 0-150 Hz, 6 branches per whirl (ROSS: frequencies=12). Medians of --repeat runs.
"""
import argparse
import json
import math
import os
import statistics
import subprocess
import tempfile
import time
from pathlib import Path

import numpy as np

import ambrotor as ab

ROOT = Path(__file__).resolve().parents[2]
FIXTURE = ROOT / "tests" / "fixtures" / "ross" / "rotor_example.toml"
TARGET = Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))


def median_time(f, repeat):
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        f()
        times.append(time.perf_counter() - t)
    return statistics.median(times), min(times)


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--repeat", type=int, default=5)
    p.add_argument("--max-hz", type=float, default=150.0)
    p.add_argument("--speeds", type=int, default=101)
    a = p.parse_args()
    speeds = np.linspace(0.0, a.max_hz, a.speeds)
    rotor = ab.Rotor.from_ross(FIXTURE)
    rotor.campbell(speeds)  # warm-up (thread pool)

    subprocess.run(["cargo", "build", "--release", "--quiet", "--manifest-path",
                    str(ROOT / "python" / "bench" / "Cargo.toml"), "--bin", "campbell-timing"], check=True)
    subprocess.run(["cargo", "build", "--release", "--quiet", "--bin", "ambrotor"], check=True, cwd=ROOT)
    # Python and Rust calls interleaved, so that a change of the machine's load hits both.
    py_times, rust_times = [], []
    with tempfile.TemporaryDirectory() as d:
        toml = Path(d) / "rotor_example.toml"
        subprocess.run([str(TARGET / "release" / "ambrotor"), "import-ross", str(FIXTURE), "--out", str(toml)],
                       check=True, capture_output=True)
        for _ in range(a.repeat):
            py_times.append(median_time(lambda: rotor.campbell(speeds), 1)[0])
            out = subprocess.run([str(TARGET / "release" / "campbell-timing"), str(toml), str(a.max_hz),
                                  str(a.speeds), "6", "2"], check=True, capture_output=True, text=True)
            rust_times.append(json.loads(out.stdout)["min_s"])
    py_med, py_min = statistics.median(py_times), min(py_times)
    rust = {"median_s": statistics.median(rust_times), "min_s": min(rust_times)}
    result = {
        "rotor": "ROSS rotor_example()", "speeds": a.speeds, "max_hz": a.max_hz, "repeat": a.repeat,
        "python_median_s": py_med, "python_min_s": py_min,
        "rust_median_s": rust["median_s"], "rust_min_s": rust["min_s"],
        "python_over_rust_median": py_med / rust["median_s"],
        "python_over_rust_min": py_min / rust["min_s"], "load_average": os.getloadavg(),
    }
    try:
        import ross as rs
        r = rs.Rotor.load(str(FIXTURE))
        w = speeds * 2 * math.pi
        r.run_campbell(w[:3], frequencies=12)  # warm-up (imports, caches)

        def ross_run():
            if hasattr(r.run_modal, "cache_clear"):
                r.run_modal.cache_clear()
            r.run_campbell(w, frequencies=12)
        result["ross_run_campbell_median_s"], _ = median_time(ross_run, max(1, min(a.repeat, 3)))
        import importlib.metadata as md
        result["ross_version"] = md.version("ross-rotordynamics")
    except ImportError:
        result["ross_run_campbell_median_s"] = None
    print(json.dumps(result, indent=1))


if __name__ == "__main__":
    main()
