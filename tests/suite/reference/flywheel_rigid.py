"""Independent closed loop at rest of tests/suite/reference/flywheel_rigid.toml (reference values
for tests/suite/rigid_shape.rs): Euler-Bernoulli beam elements with rotary inertia (the file has
no shear), the disc lumped at its node, modal damping on the elastic free-free modes, one plane
(at rest the planes are alike), the AMB force f = k_i i + k_s x at each AMB node and the file's
transfer function C(s) = (n1 s + n0)/(s + w_f) per AMB, i = -C(s) y. Prints the oscillating
closed-loop poles (frequency, damping ratio, share of kinetic energy in rigid-body motion) and
the real ones. No code of ambrotor is used.

Run:  python3 flywheel_rigid.py
"""

import tomllib
from pathlib import Path

import numpy as np
import scipy.linalg as sl

spec = tomllib.loads((Path(__file__).parent / "flywheel_rigid.toml").read_text())
sh, disk = spec["shaft"][0], spec["disk"][0]
mat = spec["material"][0]
ne, L = sh["elements"], sh["length"]
z = np.linspace(0.0, L, ne + 1)
n = 2 * (ne + 1)
rho, E = mat["density"], mat["youngs_modulus"]
A = np.pi * sh["outer_diameter"] ** 2 / 4
I = np.pi * sh["outer_diameter"] ** 4 / 64
M, K = np.zeros((n, n)), np.zeros((n, n))
for e in range(ne):
    h = z[e + 1] - z[e]
    ke = E * I / h**3 * np.array([[12, 6 * h, -12, 6 * h], [6 * h, 4 * h * h, -6 * h, 2 * h * h],
                                  [-12, -6 * h, 12, -6 * h], [6 * h, 2 * h * h, -6 * h, 4 * h * h]])
    mt = rho * A * h / 420 * np.array([[156, 22 * h, 54, -13 * h], [22 * h, 4 * h * h, 13 * h, -3 * h * h],
                                       [54, 13 * h, 156, -22 * h], [-13 * h, -3 * h * h, -22 * h, 4 * h * h]])
    mr = rho * I / (30 * h) * np.array([[36, 3 * h, -36, 3 * h], [3 * h, 4 * h * h, -3 * h, -h * h],
                                        [-36, -3 * h, 36, -3 * h], [3 * h, -h * h, -3 * h, 4 * h * h]])
    s = slice(2 * e, 2 * e + 4)
    K[s, s] += ke
    M[s, s] += mt + mr


def node(zz):
    return int(np.argmin(np.abs(z - zz)))


i = node(disk["z"])
M[2 * i, 2 * i] += disk["mass"]
M[2 * i + 1, 2 * i + 1] += disk["diametral_inertia"]
w2, phi = sl.eigh(K, M)
w = np.sqrt(np.clip(w2, 0, None))
zeta = spec["erom"]["damping_ratio"]
C = sum(2 * zeta * w[r] * np.outer(M @ phi[:, r], M @ phi[:, r]) for r in range(2, n))
rigid = phi[:, :2]  # the rigid-body plane modes (translation, tilt)

ambs = spec["amb"]
na = len(ambs)
Bf = np.zeros((n, na))
for j, a in enumerate(ambs):
    Bf[2 * node(a["z"]), j] = a["current_gain"]
    K[2 * node(a["z"]), 2 * node(a["z"])] -= a["negative_stiffness"]
Cy = np.zeros((na, n))
for j, s_ in enumerate(spec["sensor"]):
    Cy[j, 2 * node(s_["z"])] = 1.0
laws = [spec["controller"]["amb"][a["name"]] for a in ambs]
n1 = np.array([l["gain"] * l["numerator"][0] for l in laws])
n0 = np.array([l["gain"] * l["numerator"][1] for l in laws])
wf = np.array([l["denominator"][1] for l in laws])
# x_c' = -w_f x_c + y;  i = -(n1 y + (n0 - n1 w_f) x_c).
Mi = np.linalg.inv(M)
D, R = np.diag(n1), np.diag(n0 - n1 * wf)
Aq = np.block([[np.zeros((n, n)), np.eye(n), np.zeros((n, na))],
               [-Mi @ (K + Bf @ D @ Cy), -Mi @ C, -Mi @ Bf @ R],
               [Cy, np.zeros((na, n)), -np.diag(wf)]])
lam, V = np.linalg.eig(Aq)
# The share of a pole's kinetic energy carried by rigid-body motion: project the displacement
# on the rigid modes (mass-orthogonal to the elastic ones).
rows = []
for k in np.argsort(np.abs(lam)):
    l = lam[k]
    if abs(l) > 2 * np.pi * 3000 or l.imag < 0:
        continue
    q = V[:n, k]
    coef = np.linalg.solve(rigid.T @ M @ rigid, rigid.T @ M @ q)
    qr = rigid @ coef
    share = np.real(np.vdot(qr, M @ qr)) / np.real(np.vdot(q, M @ q))
    rows.append((abs(l.imag) / (2 * np.pi), -l.real / abs(l), share, l.real))
print("free-free elastic modes, Hz:", np.round(w[2:5] / (2 * np.pi), 3).tolist())
for f, zt, sh_, re in rows:
    print(f"f {f:10.4f} Hz  zeta {zt:8.5f}  rigid share {sh_:6.3f}  Re {re:10.3f}")
