"""Independent full-FE closed loop of tests/suite/reference/flywheel_spillover.toml (reference
values for tests/suite/whole_rotor.rs): numpy FE of the Rayleigh beam (the closed forms of the
cylindrical element, no shear), the disk lumped at its node, modal damping on every elastic
free-free mode, the AMB force law f = k_i i + k_s x, and the file's PID closed per axis, its
sensor the nearest one. No code of ambrotor is used.

The file's [[controller.notch_filter]] tables (an analog loop: no pre-warping) run after the PID
of the AMBs they name, each N(s) = (s^2 + 2 g zeta w s + w^2)/(s^2 + 2 zeta w s + w^2),
zeta = width/(2 f), g = 10^(-depth/20), realised by scipy's tf2ss.

Run:  python3 whole_rotor_loop.py > ../../fixtures/whole_rotor_flywheel.json
      python3 whole_rotor_loop.py FILE.toml   (a copy of the flywheel with notch filters)
"""

import json
import tomllib
from pathlib import Path

import sys

import numpy as np
import scipy.linalg as sl
import scipy.signal as ss

HERE = Path(__file__).parent
FILE = Path(sys.argv[1]) if len(sys.argv) > 1 else HERE / "flywheel_spillover.toml"
spec = tomllib.loads(FILE.read_text())
mat = spec["material"][0]
sh = spec["shaft"][0]
rho, E = mat["density"], mat["youngs_modulus"]
L, d, ne = sh["length"], sh["outer_diameter"], sh["elements"]
h = L / ne
A, I = np.pi * d**2 / 4, np.pi * d**4 / 64
nodes = np.linspace(0.0, L, ne + 1)
n = 2 * (ne + 1)  # plane DOF (w, theta) per node

k_e = E * I / h**3 * np.array(
    [[12, 6 * h, -12, 6 * h], [6 * h, 4 * h * h, -6 * h, 2 * h * h],
     [-12, -6 * h, 12, -6 * h], [6 * h, 2 * h * h, -6 * h, 4 * h * h]])
m_t = rho * A * h / 420 * np.array(
    [[156, 22 * h, 54, -13 * h], [22 * h, 4 * h * h, 13 * h, -3 * h * h],
     [54, 13 * h, 156, -22 * h], [-13 * h, -3 * h * h, -22 * h, 4 * h * h]])
m_r = rho * I / (30 * h) * np.array(
    [[36, 3 * h, -36, 3 * h], [3 * h, 4 * h * h, -3 * h, -h * h],
     [-36, -3 * h, 36, -3 * h], [3 * h, -h * h, -3 * h, 4 * h * h]])
M, K, G = np.zeros((n, n)), np.zeros((n, n)), np.zeros((n, n))
for e in range(ne):
    s = slice(2 * e, 2 * e + 4)
    K[s, s] += k_e
    M[s, s] += m_t + m_r
    G[s, s] += 2 * m_r


def node(z):
    i = int(np.argmin(np.abs(nodes - z)))
    assert abs(nodes[i] - z) < 1e-9
    return i


for disk in spec["disk"]:
    i = node(disk["z"])
    M[2 * i, 2 * i] += disk["mass"]
    M[2 * i + 1, 2 * i + 1] += disk["diametral_inertia"]
    G[2 * i + 1, 2 * i + 1] += disk["polar_inertia"]

# Modal damping on every elastic free-free mode of the plane: C = M Phi diag(2 zeta w) Phi^T M.
zeta = spec["erom"]["damping_ratio"]
w2, phi = sl.eigh(K, M)
w = np.sqrt(np.clip(w2, 0, None))
el = np.arange(n) >= 2
C = M @ phi[:, el] @ np.diag(2 * zeta * w[el]) @ phi[:, el].T @ M

ambs, sensors = spec["amb"], spec["sensor"]
c = spec["controller"]
kp, kd, wd = c["kp"], c["kd"], 2 * np.pi * c["derivative_filter_hz"]


def notches(amb):
    """The notch sections of AMB `amb` in series, as one state space (A, B, C, D)."""
    A, B, Cn, D = np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((1, 0)), np.eye(1)
    for nf in c.get("notch_filter", []):
        if nf.get("amb", amb) != amb:
            continue
        f, width, depth = nf["frequency_hz"], nf["width_hz"], nf.get("depth_db", 40.0)
        zn, g, wn = width / (2 * f), 10 ** (-depth / 20), 2 * np.pi * f
        a2, b2, c2, d2 = ss.tf2ss([1, 2 * g * zn * wn, wn * wn], [1, 2 * zn * wn, wn * wn])
        A = np.block([[A, np.zeros((A.shape[0], 2))], [b2 @ Cn, a2]])
        B = np.vstack([B, b2 @ D])
        Cn = np.hstack([d2 @ Cn, c2])
        D = d2 @ D
    return A, B, Cn, D


def closed_loop(speed_hz):
    """The closed loop state matrix: (q_x, q_y, dq_x, dq_y, x_c per axis)."""
    Om = 2 * np.pi * speed_hz
    N = 2 * n
    Mf = np.kron(np.eye(2), M)
    Kf = np.kron(np.eye(2), K)
    Cf = np.kron(np.eye(2), C) + Om * np.block([[np.zeros((n, n)), G], [-G, np.zeros((n, n))]])
    axes = []  # (force row index in q, sensor row index in q, k_i)
    for a in ambs:
        near = min(sensors, key=lambda s: abs(s["z"] - a["z"]))
        for p in range(2):
            fa, ys = p * n + 2 * node(a["z"]), p * n + 2 * node(near["z"])
            Kf[fa, fa] -= a["negative_stiffness"]
            axes.append((fa, ys, a["current_gain"]))
    na = len(axes)
    nn = [notches(a["name"]) for a in ambs for _ in range(2)]
    nt = 2 * N + na + sum(x[0].shape[0] for x in nn)
    Minv = np.linalg.inv(Mf)
    Acl = np.zeros((nt, nt))
    Acl[:N, N:2 * N] = np.eye(N)
    Acl[N:2 * N, :N] = -Minv @ Kf
    Acl[N:2 * N, N:2 * N] = -Minv @ Cf
    # e = -y; x_c' = -wd x_c + e; u = (kp + kd wd) e - kd wd^2 x_c; the notches take u to i.
    off = 2 * N + na
    for k, (fa, ys, ki) in enumerate(axes):
        xc = 2 * N + k
        Acl[xc, xc] = -wd
        Acl[xc, ys] = -1.0
        u = np.zeros(nt)
        u[ys] = -(kp + kd * wd)
        u[xc] = -kd * wd * wd
        An, Bn, Cn, Dn = nn[k]
        m = An.shape[0]
        Acl[off:off + m, off:off + m] = An
        Acl[off:off + m, :] += np.outer(Bn[:, 0], u)
        current = Dn[0, 0] * u
        current[off:off + m] += Cn[0]
        off += m
        Acl[N:2 * N, :] += np.outer(Minv[:, fa], ki * current)
    return Acl


out = {"cutoff_hz": 1200.0, "speeds_hz": [0.0, 200.0, 400.0], "poles": []}
for s in out["speeds_hz"]:
    lam = np.linalg.eigvals(closed_loop(s))
    lam = lam[(lam.imag >= 0) & (np.abs(lam) < 2 * np.pi * out["cutoff_hz"])]
    lam = lam[np.argsort(np.abs(lam))]
    out["poles"].append([[float(l.real), float(l.imag)] for l in lam])
    if s == out["speeds_hz"][-1]:
        osc = lam[lam.imag > 1e-6 * np.abs(lam)]
        worst = osc[np.argmax(osc.real / np.abs(osc))]
        out["least_damped_at_top"] = {
            "frequency_hz": float(worst.imag / (2 * np.pi)),
            "damping_ratio": float(-worst.real / abs(worst)),
        }
print(json.dumps(out, indent=1))
