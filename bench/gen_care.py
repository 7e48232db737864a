#!/usr/bin/env python3
"""Write a deterministic, lightly damped, AMB-like CARE/LQR problem (no random numbers).

Two lateral planes x, y with n_modes mass-normalised modes each (2 rigid modes made unstable
by the bearings' negative stiffness, then flexible modes from 160 Hz up with 0.2 % damping),
gyroscopic coupling of the x and y copies of each mode at a fixed spin, 4 inputs (AMB coil
currents at two stations, x and y, k_i = 40 N/A), 4 displacement sensors. Q = 1e12 C'C
(1 um of sensor displacement costs 1) + 1e-3 on the modal velocities, R = I (per A^2).
States: [q; dq/dt], 4*n_modes in all (n_modes = 50 -> 200 states).

    python3 gen_care.py --modes 50 --out models/care200.json
"""
import argparse
import json
import math

import numpy as np


def build(n_modes, spin_hz=200.0):
    L = 0.6
    m_tot, J = 11.0, 0.33              # kg, kg m^2 (the paper's rotor size)
    ks, ki = 2.0e5, 40.0               # N/m negative stiffness per bearing, N/A
    za, zs = (0.12, 0.54), (0.08, 0.58)  # actuator and sensor stations, m

    def phi(i, z):                     # mass-normalised shape of mode i at z (1/sqrt(kg))
        if i == 0:
            return 1.0 / math.sqrt(m_tot)
        if i == 1:
            return (z - L / 2) / math.sqrt(J)
        return math.sqrt(2.0 / m_tot) * math.cos((i - 1) * math.pi * z / L)

    w2 = np.empty(n_modes)
    zeta = np.full(n_modes, 0.002)
    gyr = np.empty(n_modes)
    for i in range(n_modes):
        if i < 2:
            # bearing negative stiffness on the rigid modes: w^2 = -sum ks phi^2
            w2[i] = -sum(ks * phi(i, z) ** 2 for z in za)
            gyr[i] = 0.0 if i == 0 else 0.35
        else:
            f = 160.0 * (i - 1) ** 1.6
            w2[i] = (2 * math.pi * f) ** 2
            gyr[i] = 0.04
    n = 2 * n_modes                    # DOF: x modes, then y modes
    K = np.zeros((n, n))
    D = np.zeros((n, n))
    G = np.zeros((n, n))
    for i in range(n_modes):
        for p in (0, n_modes):
            K[p + i, p + i] = w2[i]
            D[p + i, p + i] = 2 * zeta[i] * math.sqrt(abs(w2[i]))
        G[i, n_modes + i] = gyr[i]
        G[n_modes + i, i] = -gyr[i]
    omega = 2 * math.pi * spin_hz
    Bq = np.zeros((n, 4))
    Cq = np.zeros((4, n))
    for a, z in enumerate(za):
        for i in range(n_modes):
            Bq[i, a] = ki * phi(i, z)                    # x-plane coil a
            Bq[n_modes + i, 2 + a] = ki * phi(i, z)      # y-plane coil a
    for s, z in enumerate(zs):
        for i in range(n_modes):
            Cq[s, i] = phi(i, z)
            Cq[2 + s, n_modes + i] = phi(i, z)
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-K, -(D + omega * G)]])
    B = np.vstack([np.zeros((n, 4)), Bq])
    C = np.hstack([Cq, np.zeros((4, n))])
    Q = 1e12 * C.T @ C
    Q[n:, n:] += 1e-3 * np.eye(n)
    Q = 0.5 * (Q + Q.T)               # exactly symmetric (python-control checks)
    R = np.eye(4)
    return A, B, Q, R


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--modes", type=int, default=50, help="modes per plane; states = 4 x modes")
    p.add_argument("--out", required=True)
    a = p.parse_args()
    A, B, Q, R = build(a.modes)
    doc = {"description": f"gen_care.py --modes {a.modes}: AMB-like rotor, {A.shape[0]} states, 4 inputs",
           "A": A.tolist(), "B": B.tolist(), "Q": Q.tolist(), "R": R.tolist()}
    with open(a.out, "w") as f:
        json.dump(doc, f)


if __name__ == "__main__":
    main()
