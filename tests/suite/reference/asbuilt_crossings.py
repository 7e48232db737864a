"""Independent 1x crossings of the full-FE sampled loop of an example as built, for PID alone and
PID + LQG (reference values for tests/suite/critical_crossings.rs).

The plant is the numpy FE rotor with its chain of asbuilt_sampled_loop.py (exact ZOH, the delay
as whole samples). PID alone is that script's own DSP law (Tustin). PID + LQG is the DSP's
exported controller (`ambrotor export-controller`, lqg/controller.json, stepped as
asbuilt_dsp_loop.py steps it), its scheduled tables (LQ gain, Kalman predictor) interpolated
linearly between the export's grid speeds, as the DSP does.

Method, eigenvalues only:
- scan: the loop's poles s = ln z / T at speeds 0, STEP, ..., TOP; the oscillating ones
  (Im > 0) below CUTOFF_HZ, a plant mode above the Nyquist frequency seen aliased left out;
- follow: the poles of neighbouring speeds paired one-to-one by their distance in the complex
  plane (scipy's linear_sum_assignment: no pole followed twice; the two copies of a repeated
  pole at rest are two poles, one into each whirl);
- a crossing where g = f - speed of a followed pole changes sign from + to -, refined by the
  Illinois regula falsi on g, the pole at each estimate the one nearest (complex plane) to the
  straight line between the bracket's poles, to 1e-7 Hz;
- at the crossing one eigenvector (inverse iteration) gives the whirl (forward when the x- and
  y-plane displacements turn with the spin: sum Im(conj(v_x) v_y) < 0) and the share of the
  eigenvector's norm in the rotor's states; only poles of the rotor (ROTOR_SHARE) with a
  resonance (zeta < 1/sqrt 2) are kept, as the tool does. No code of ambrotor is used.

BLAS threads are set to one: on a shared machine a 464-state eigen-solve is ten times faster so.

Run:  python3 asbuilt_crossings.py seed_rotor pid > ../../fixtures/crossings_seed_pid.json
      ambrotor export-controller examples/ufu_amb_rig.toml --out /tmp/exp
      python3 asbuilt_crossings.py ufu_amb_rig lqg /tmp/exp > ../../fixtures/crossings_ufu_lqg.json
"""

import os

for _v in ["OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"]:
    os.environ.setdefault(_v, "1")

import json  # noqa: E402
import sys  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402
from scipy.optimize import linear_sum_assignment  # noqa: E402

ARGS = list(sys.argv)
NAME, KIND = ARGS[1], ARGS[2]
EXPORT = Path(ARGS[3]) if len(ARGS) > 3 else None
sys.argv = [ARGS[0], NAME]  # the FE plant of the example (its argv[2] would be speeds)
sys.path.insert(0, str(Path(__file__).resolve().parent))
import asbuilt_sampled_loop as fe  # noqa: E402  (the FE plant and PID of the same example)

CUTOFF_HZ = 1000.0
STEP_HZ = float(os.environ.get("CROSSING_STEP_HZ", "5"))
TOL_HZ = 1e-7
# A pole with less than this of its eigenvector's squared norm (unit vector) in the rotor's
# states is the controller's (the rotor does not move in it: no resonance of the rotor).
ROTOR_SHARE = 1e-9

if KIND == "lqg":
    sys.argv = [ARGS[0], NAME, str(EXPORT)]  # the FE plant above is imported already
    import asbuilt_dsp_loop as dsp  # noqa: E402  (the exported controller as the DSP steps it)

    CTRL = json.loads((EXPORT / "lqg" / "controller.json").read_text())
    GRID = CTRL["speeds_hz"]
    TOP_HZ = GRID[-1]
else:
    CTRL, GRID, TOP_HZ = None, None, 400.0


def scheduled(speed_hz):
    """The exported controller at `speed_hz`: its tables linear between the grid speeds."""
    g = GRID
    j = min(max(int(np.searchsorted(g, speed_hz, side="right")) - 1, 0), len(g) - 2)
    w = min(max((speed_hz - g[j]) / (g[j + 1] - g[j]), 0.0), 1.0)
    c = dict(CTRL)
    for key in ["k", "phi_o", "gamma_o"]:
        if isinstance(CTRL[key][0], list):
            a, b = np.array(CTRL[key][j]), np.array(CTRL[key][j + 1])
            c[key] = [list((1 - w) * a + w * b)]
    return c


def loop(speed_hz):
    """The loop's one-sample matrix at `speed_hz` and the plant's continuous poles."""
    if KIND == "pid":
        return fe.sampled_loop(speed_hz)
    return dsp.loop(scheduled(speed_hz), 0, speed_hz)


def poles(speed_hz):
    """The oscillating poles (Im s > 0) below the cut-off at `speed_hz`, and the loop."""
    m, plant_poles = loop(speed_hz)
    z = np.linalg.eigvals(m)
    lam = np.log(z.astype(complex)) / fe.T
    keep = [l for l in lam
            if l.imag > 1e-6 * abs(l) and abs(l) < 2 * np.pi * CUTOFF_HZ
            and not fe.aliased(l, plant_poles)]
    return np.array(keep), m


def follow(a, b):
    """One-to-one pairs (i, j) of the poles a (one speed) and b (the next), nearest first."""
    if len(a) == 0 or len(b) == 0:
        return []
    cost = np.abs(a[:, None] - b[None, :])
    rows, cols = linear_sum_assignment(cost)
    return list(zip(rows, cols))


def hz(l):
    return l.imag / (2 * np.pi)


def vector(m, l):
    """The eigenvector of the loop `m` of the pole `l` (inverse iteration at z = e^{l T})."""
    z = np.exp(l * fe.T)
    a = m - z * (1 + 1e-13) * np.eye(m.shape[0])
    v = np.ones(m.shape[0], dtype=complex)
    for _ in range(3):
        v = np.linalg.solve(a, v)
        v /= np.linalg.norm(v)
    return v


def refine(s0, l0, s1, l1):
    """The crossing of the pole followed from (s0, l0) to (s1, l1) (Illinois regula falsi)."""
    ends = [[s0, hz(l0) - s0, l0, 1.0], [s1, hz(l1) - s1, l1, 1.0]]
    last, s, q, m = None, s1, l1, None
    for _ in range(60):
        w0, w1 = ends[0][1] * ends[0][3], ends[1][1] * ends[1][3]
        t = w0 / (w0 - w1)
        s = ends[0][0] + t * (ends[1][0] - ends[0][0])
        near = ends[0][2] + t * (ends[1][2] - ends[0][2])
        ps, m = poles(s)
        q = ps[np.argmin(np.abs(ps - near))]
        g = hz(q) - s
        if abs(g) <= TOL_HZ:
            break
        side = 0 if g > 0 else 1
        ends[side] = [s, g, q, 1.0]
        if last == side:
            ends[1 - side][3] *= 0.5
        last = side
    return s, q, m


def describe(s, q, m):
    """The crossing at speed s of pole q of loop m: damping, whirl, rotor share."""
    v = vector(m, q)
    n = fe.n
    vx, vy = v[0:n:2], v[n:2 * n:2]
    turn = np.sum(np.imag(np.conj(vx) * vy))
    share = np.linalg.norm(v[:4 * n]) ** 2
    return {"speed_hz": float(s), "damping_ratio": float(-q.real / abs(q)),
            "whirl": "forward" if turn < 0 else "backward", "rotor_share": float(share)}


def crossings():
    grid = np.arange(0.0, TOP_HZ + 1e-9, STEP_HZ)
    if grid[-1] < TOP_HZ - 1e-9:
        grid = np.append(grid, TOP_HZ)
    pts = [poles(s)[0] for s in grid]
    out = []
    for i in range(len(grid) - 1):
        s0, s1 = grid[i], grid[i + 1]
        for a, b in follow(pts[i], pts[i + 1]):
            l0, l1 = pts[i][a], pts[i + 1][b]
            if hz(l0) - s0 > 0 >= hz(l1) - s1:
                c = describe(*refine(s0, l0, s1, l1))
                if c["damping_ratio"] < 1 / np.sqrt(2) and c["rotor_share"] > ROTOR_SHARE:
                    out.append(c)
    return sorted(out, key=lambda c: c["speed_hz"]), grid


if __name__ == "__main__":
    found, grid = crossings()
    print(json.dumps({"rotor": f"examples/{NAME}.toml", "controller": KIND,
                      "scan_hz": [0.0, float(grid[-1]), STEP_HZ],
                      "gain_grid_hz": GRID, "crossings": found}, indent=1))
