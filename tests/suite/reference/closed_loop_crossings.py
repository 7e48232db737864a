"""Independent closed-loop critical speeds of an example as built (reference values for
tests/suite/critical_machine.rs): the crossings with 1x of the poles of PID alone's sampled loop
on the full FE rotor of asbuilt_sampled_loop.py (its numpy Timoshenko FE, AMB force law, chain,
Tustin law and exact hold; that script's definitions are executed here, its own pole table is
not), forward and backward. No code of ambrotor is used.

A crossing: on a 10 Hz grid of speeds, a pole below the cut-off with damped frequency f > speed
whose nearest pole (in the s-plane) at the next speed has f <= speed; then refined by regula
falsi on g = f - speed (the pole followed as the nearest to the last one) to 1e-6 Hz. The whirl
of the pole: with the eigenvector's x- and y-plane translations v_x, v_y of every node,
sum Im(conj(v_x) v_y) < 0 is forward (x = cos wt, y = sin wt has v_y = -j v_x).

Run:  python3 closed_loop_crossings.py seed_rotor > ../../fixtures/critical_seed_sampled.json
"""

import json
import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
source = (HERE / "asbuilt_sampled_loop.py").read_text()
definitions = source[: source.index("\npoles = []")]
ns = {"__file__": str(HERE / "asbuilt_sampled_loop.py")}
exec(compile(definitions, "asbuilt_sampled_loop.py", "exec"), ns)

T = ns["T"]
n = ns["n"]
TOP_HZ = 400.0
STEP_HZ = 10.0
CUTOFF_HZ = 1900.0


def poles(speed_hz):
    """(s, whirl) of the loop's poles with Im s > 0 below the cut-off, not aliased."""
    loop, plant_poles = ns["sampled_loop"](speed_hz)
    z, v = np.linalg.eig(loop)
    out = []
    for k in range(z.size):
        lam = np.log(complex(z[k])) / T
        if lam.imag <= 0 or abs(lam) > 2 * np.pi * CUTOFF_HZ or ns["aliased"](lam, plant_poles):
            continue
        vx = v[0:n:2, k]
        vy = v[n:2 * n:2, k]
        turn = float(np.sum((np.conj(vx) * vy).imag))
        out.append((lam, "forward" if turn < 0 else "backward"))
    return out


def freq(lam):
    return lam.imag / (2 * np.pi)


def nearest(ps, lam):
    return min(ps, key=lambda p: abs(p[0] - lam))


grid = np.arange(0.0, TOP_HZ + 1e-9, STEP_HZ)
table = [poles(s) for s in grid]
crossings = []
for i in range(len(grid) - 1):
    s0, s1 = grid[i], grid[i + 1]
    for lam0, whirl in table[i]:
        if freq(lam0) <= s0:
            continue
        lam1, _ = nearest(table[i + 1], lam0)
        if freq(lam1) > s1:
            continue
        a, ga, b, gb = s0, freq(lam0) - s0, s1, freq(lam1) - s1
        last = lam0
        for _ in range(30):
            s = a + (b - a) * ga / (ga - gb)
            lam, w = nearest(poles(s), last)
            g = freq(lam) - s
            last = lam
            if abs(g) < 1e-6:
                break
            if g > 0:
                a, ga = s, g
            else:
                b, gb = s, g
        crossings.append({
            "speed_hz": float(s),
            "damping_ratio": float(-lam.real / abs(lam)),
            "whirl": w,
        })
crossings.sort(key=lambda c: c["speed_hz"])
print(json.dumps({
    "rotor": f"examples/{ns['NAME']}.toml",
    "controller": "pid",
    "gains_a_per_m": ns["GAINS"],
    "top_hz": TOP_HZ,
    "step_hz": STEP_HZ,
    "cutoff_hz": CUTOFF_HZ,
    "crossings": crossings,
}, indent=1))
