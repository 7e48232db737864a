"""Independent 1x crossings of PID alone on the full-FE sampled loop of an example as built
(reference values for tests/suite/critical_crossings.rs): the numpy FE plant and the DSP's PID of
asbuilt_sampled_loop.py, its closed-loop poles s = ln z / T against speed on a 2 Hz grid, each
oscillating pole below the cut-off followed to the next speed by its nearest pole (mutually
nearest), a crossing where f - speed changes sign from + to -, refined by the secant on g = f -
speed with the loop re-solved there (to 1e-6 Hz), with its damping ratio and whirl (forward when
the x- and y-plane displacements at the AMB nodes turn with the spin). Only poles with a
resonance (zeta < 1/sqrt 2) are kept, as the tool does. No code of ambrotor is used.

Run:  python3 asbuilt_crossings.py seed_rotor > ../../fixtures/crossings_seed_pid.json
"""

import json
import sys
from pathlib import Path

import numpy as np

ARGS = list(sys.argv)
NAME = ARGS[1]
sys.argv = [ARGS[0], NAME]
sys.path.insert(0, str(Path(__file__).resolve().parent))
import asbuilt_sampled_loop as fe  # noqa: E402  (the FE plant and PID of the same example)

GRID_HZ = np.arange(0.0, 400.0 + 1e-9, 2.0)
CUTOFF_HZ = 1000.0


def poles(speed_hz):
    """The oscillating poles (Im > 0) below the cut-off: (s, whirl) with whirl +1 forward."""
    loop, plant_poles = fe.sampled_loop(speed_hz)
    z, V = np.linalg.eig(loop)
    lam = np.log(z.astype(complex)) / fe.T
    n = fe.n
    out = []
    for k, l in enumerate(lam):
        if l.imag <= 1e-6 or abs(l) > 2 * np.pi * CUTOFF_HZ or fe.aliased(l, plant_poles):
            continue
        vx = V[0:n:2, k]
        vy = V[n:2 * n:2, k]
        turn = np.sum(np.imag(np.conj(vx) * vy))
        out.append((l, "forward" if turn < 0 else "backward"))
    return out


def nearest(ps, s, whirl):
    c = [p for p in ps if p[1] == whirl]
    return min(c, key=lambda p: abs(p[0] - s)) if c else None


def crossings():
    pts = [poles(s) for s in GRID_HZ]
    out = []
    for i in range(len(GRID_HZ) - 1):
        s0, s1 = GRID_HZ[i], GRID_HZ[i + 1]
        for p0 in pts[i]:
            f0 = p0[0].imag / (2 * np.pi)
            if f0 <= s0:
                continue
            p1 = nearest(pts[i + 1], p0[0], p0[1])
            if p1 is None or nearest(pts[i], p1[0], p1[1]) is not p0:
                continue
            f1 = p1[0].imag / (2 * np.pi)
            g0, g1 = f0 - s0, f1 - s1
            if g1 > 0:
                continue
            a, b, ga, gb, pa = s0, s1, g0, g1, p0
            for _ in range(30):
                s = a + (b - a) * ga / (ga - gb)
                q = nearest(poles(s), pa[0], pa[1])
                g = q[0].imag / (2 * np.pi) - s
                if abs(g) < 1e-6:
                    break
                if g > 0:
                    a, ga, pa = s, g, q
                else:
                    b, gb = s, g
            zeta = -q[0].real / abs(q[0])
            if zeta < 1 / np.sqrt(2):
                out.append({"speed_hz": float(s), "damping_ratio": float(zeta), "whirl": q[1]})
    return sorted(out, key=lambda c: c["speed_hz"])


if __name__ == "__main__":
    print(json.dumps({"rotor": f"examples/{NAME}.toml", "controller": "pid",
                      "grid_hz": [0.0, 400.0, 2.0], "crossings": crossings()}, indent=1))
