"""Independent 1x control current of PID alone on the full-FE sampled loop of an example as built
(reference values for tests/suite/api617_current.rs): the numpy FE plant and the DSP's PID of
asbuilt_sampled_loop.py (Tustin law, plant and chain by exact ZOH) driven by an unbalance force
rotating forward at the AMB stations, U/n at each of the n AMBs, in phase and in anti-phase:
F_x = (U/n) W^2, F_y = -j F_x, applied continuously (not held): over one sample the force adds
int_0^T e^{A(T-t)} B_f e^{jWt} dt F to the state (Van Loan's exponential of [[A, B_f], [0, jW]]).
The steady state X e^{jWkT} of the one-sample loop gives the DSP's current command i[k] per axis;
printed per speed, the largest command amplitude of each AMB over its axes and both placements
(the hold and the amplifier's lag, closed forms, are not applied). No code of ambrotor is used.

Run:  python3 asbuilt_one_x_current.py seed_rotor > ../../fixtures/one_x_current_seed.json
"""

import json
import sys
from pathlib import Path

import numpy as np
import scipy.linalg as sl

ARGS = list(sys.argv)
NAME = ARGS[1]
sys.argv = [ARGS[0], NAME]
sys.path.insert(0, str(Path(__file__).resolve().parent))
import asbuilt_sampled_loop as fe  # noqa: E402  (the FE plant and PID of the same example)

U_KG_M = 1e-4  # total unbalance, kg m
SPEEDS_HZ = [60.0, 120.0, 250.0, 380.0]


def commands(speed_hz):
    Phi, Gam, Cp, A, axes = fe.sampled_plant(speed_hz)
    laws = [fe.tustin(*fe.law(a)) for a, _ in axes]
    Ak = sl.block_diag(*[l[0] for l in laws])
    Bk = sl.block_diag(*[l[1] for l in laws])
    Ck = sl.block_diag(*[l[2] for l in laws])
    Dk = sl.block_diag(*[l[3] for l in laws])
    n, N = fe.n, 2 * fe.n
    nx, na, nc = A.shape[0], len(axes), Ak.shape[0]
    M2inv = np.linalg.inv(sl.block_diag(fe.M, fe.M))
    Bf = np.zeros((nx, na))  # the force of each axis
    for j, (a, p) in enumerate(axes):
        Bf[N:2 * N, j] = M2inv[:, p * n + 2 * fe.node(fe.ambs[a]["z"])]
    w = 2 * np.pi * speed_hz
    big = np.zeros((nx + na, nx + na), dtype=complex)
    big[:nx, :nx], big[:nx, nx:], big[nx:, nx:] = A, Bf, 1j * w * np.eye(na)
    Gw = sl.expm(big * fe.T)[:nx, nx:]
    loop = np.block([[Phi - Gam @ Dk @ Cp, -Gam @ Ck], [Bk @ Cp, Ak]])
    z = np.exp(1j * w * fe.T)
    f = U_KG_M / len(fe.ambs) * w * w
    out = np.zeros(len(fe.ambs))
    for anti in (False, True):
        F = np.zeros(na, dtype=complex)
        for j, (a, p) in enumerate(axes):
            sign = -f if anti and a % 2 == 1 else f
            F[j] = sign if p == 0 else -1j * sign
        rhs = np.concatenate([Gw @ F, np.zeros(nc)])
        X = np.linalg.solve(z * np.eye(nx + nc) - loop, rhs)
        y = Cp @ X[:nx]
        i = -(Ck @ X[nx:] + Dk @ y)
        for j, (a, _) in enumerate(axes):
            out[a] = max(out[a], abs(i[j]))
    return out.tolist()


if __name__ == "__main__":
    print(json.dumps({
        "rotor": f"examples/{NAME}.toml",
        "unbalance_kg_m": U_KG_M,
        "speeds_hz": SPEEDS_HZ,
        "command_amplitude_a": [commands(s) for s in SPEEDS_HZ],
    }, indent=1))
