"""Independent thrust axis as built (reference values for tests/suite/thrust_as_built.rs): the
axis m z'' = k_s z + k_i i + f of the rotor file's [thrust] table, its PD with the filtered
derivative C(s) = k_p + k_d s/(1 + s/w_d) (w_d/2pi = the file's derivative_filter_hz, else
10 k_p/(2 pi k_d)) as a transfer function discretised by scipy (cont2discrete: bilinear for
"tustin", zoh for "zoh"), the [controller.chain] amplifier and sensor as first-order lags in a
continuous state x = (z, z', i, y_m) (i, y_m only with their lag) held over each sample with the delay tau = d T + phi split
exactly (x[k+1] = e^{AT} x + e^{A(T-phi)} int_0^phi e^{As} ds B_u u[k-d-1] + int_0^{T-phi} e^{As}
ds B_u u[k-d] + int_0^T e^{As} ds B_f f[k], each integral one Van Loan exponential), the loop closed
by python-control's feedback. A vertical rotor's weight (mass from the file's shaft and disk
rings) sags the PD: s = m g/(k_i k_p - k_s), i_s = k_p s; with [thrust] bias_current i_0 the
loop is analysed at k_s (1 + (i_s/i_0)^2). No code of ambrotor is used.

Out: per rotor file, the mass, the static point, the analog w_n and zeta, the sampled loop's
spectral radius and its levitation mode (the eigenvalue nearest e^{s_a T}), |z/F|(e^{jwT}) on the
grid of ambrotor's Fig. 14 (800 log-spaced points, 1 Hz to 1 kHz) and the response to a 10 N step
at every sample for ten periods of the analysed w_n, kept every `every` samples as ambrotor does.

Run:  python3 thrust_sampled_pd.py ../../../examples/seed_rotor.toml thrust_flywheel.toml \
          thrust_flywheel_loaded.toml > ../../fixtures/thrust_as_built.json
"""

import json
import math
import sys
import tomllib
from pathlib import Path

import control as ct
import numpy as np
import scipy.linalg as sl
import scipy.signal as ss

G = 9.80665
STEP_N = 10.0
STEP_POINTS = 2000


def ring_mass(od, idia, length, rho):
    return rho * math.pi / 4.0 * (od**2 - idia**2) * length


def rotor_mass(spec):
    rho = {m["name"]: m["density"] for m in spec["material"]}
    m = sum(ring_mass(s["outer_diameter"], s.get("inner_diameter", 0.0), s["length"], rho[s["material"]])
            for s in spec["shaft"])
    for d in spec.get("disk", []):
        m += d["mass"] if "mass" in d else ring_mass(
            d["outer_diameter"], d.get("inner_diameter", 0.0), d["width"], rho[d["material"]])
    return m


def hold(a, b, h):
    """(e^{Ah}, int_0^h e^{As} ds b) by one exponential of [[A, b], [0, 0]] h."""
    n, m = a.shape[0], b.shape[1]
    big = np.zeros((n + m, n + m))
    big[:n, :n], big[:n, n:] = a, b
    e = sl.expm(big * h)
    return e[:n, :n], e[:n, n:]


def plant(m, ks, ki, chain, T):
    """The held continuous part with its delay registers: (A, B_u, B_f, C_y, C_z)."""
    wa = 2 * math.pi * chain["amplifier_bandwidth_hz"] if "amplifier_bandwidth_hz" in chain else None
    wsn = 2 * math.pi * chain["sensor_bandwidth_hz"] if "sensor_bandwidth_hz" in chain else None
    a = np.zeros((4, 4)); bu = np.zeros((4, 1)); bf = np.zeros((4, 1))
    a[0, 1] = 1.0; a[1, 0] = ks / m; bf[1, 0] = 1.0 / m
    if wa is None:  # i = u
        bu[1, 0] = ki / m  # state 2 dropped below
    else:
        a[1, 2] = ki / m; a[2, 2] = -wa; bu[2, 0] = wa
    if wsn is None:
        cy = np.array([[1.0, 0, 0, 0]])  # state 3 dropped below
    else:
        a[3, 0] = wsn; a[3, 3] = -wsn; cy = np.array([[0, 0, 0, 1.0]])
    cz = np.array([[1.0, 0, 0, 0]])
    keep = [0, 1] + ([2] if wa is not None else []) + ([3] if wsn is not None else [])
    a, bu, bf, cy, cz = a[np.ix_(keep, keep)], bu[keep], bf[keep], cy[:, keep], cz[:, keep]
    nx = len(keep)
    tau = chain.get("delay_s", 0.0)
    d = int(math.floor(tau / T + 1e-12)); phi = tau - d * T
    if phi < 1e-12 * T:
        phi = 0.0
    ad, bfd = hold(a, bf, T)
    nreg = d + (1 if phi > 0 else 0)
    if phi > 0:
        e1, g0 = hold(a, bu, T - phi)
        g1 = e1 @ hold(a, bu, phi)[1]
        taps = {d: g0, d + 1: g1}
    else:
        taps = {d: hold(a, bu, T)[1]}
    n = nx + nreg
    A = np.zeros((n, n)); Bu = np.zeros((n, 1)); Bf = np.zeros((n, 1))
    A[:nx, :nx] = ad; Bf[:nx] = bfd
    for r, g in taps.items():  # u[k - r]: the input (r = 0) or register r
        if r == 0:
            Bu[:nx] += g
        else:
            A[:nx, nx + r - 1:nx + r] += g
    for r in range(1, nreg + 1):  # v_1[k+1] = u[k], v_r[k+1] = v_{r-1}[k]
        if r == 1:
            Bu[nx, 0] = 1.0
        else:
            A[nx + r - 1, nx + r - 2] = 1.0
    pad = lambda c: np.hstack([c, np.zeros((1, nreg))])
    return A, Bu, Bf, pad(cy), pad(cz)


def case(path):
    spec = tomllib.loads(Path(path).read_text())
    t = spec["thrust"]
    chain = spec.get("controller", {}).get("chain", {})
    fs = chain.get("sample_rate_hz", 10000.0)
    rule = chain.get("discretisation", "tustin")
    T = 1.0 / fs
    m = t.get("mass", rotor_mass(spec))
    ki, ks0, kp, kd = t["current_gain"], t["negative_stiffness"], t["kp"], t["kd"]
    fd = t.get("derivative_filter_hz", 10 * kp / (2 * math.pi * kd))
    vertical = spec.get("rotor", {}).get("orientation", "vertical") == "vertical"
    out = {"file": Path(path).name, "mass_kg": m, "vertical": vertical,
           "analog_natural_frequency_hz": math.sqrt((ki * kp - ks0) / m) / (2 * math.pi),
           "analog_damping_ratio": ki * kd / (2 * m * math.sqrt((ki * kp - ks0) / m))}
    ks = ks0
    if vertical:
        sag = m * G / (ki * kp - ks0); i_s = kp * sag
        out.update(sag_m=sag, static_current_a=i_s)
        if "bias_current" in t:
            ks = ks0 * (1 + (i_s / t["bias_current"]) ** 2)
            out["loaded_negative_stiffness_n_per_m"] = ks
    wn = math.sqrt((ki * kp - ks) / m); zeta = ki * kd / (2 * m * wn)
    out.update(analysed_natural_frequency_hz=wn / (2 * math.pi), analysed_damping_ratio=zeta)
    A, Bu, Bf, Cy, Cz = plant(m, ks, ki, chain, T)
    wd = 2 * math.pi * fd
    num, den = [kp / wd + kd, kp], [1.0 / wd, 1.0]
    method = {"tustin": "bilinear", "zoh": "zoh"}[rule]
    nk, dk, _ = ss.cont2discrete((num, den), T, method=method)
    ak, bk, ck, dkk = ss.tf2ss(np.ravel(nk), np.ravel(dk))
    P = ct.ss(A, np.hstack([Bu, Bf]), np.vstack([Cy, Cz]), np.zeros((2, 2)), T)
    nkx = ak.shape[0]
    K2 = ct.ss(ak, np.hstack([bk, np.zeros((nkx, 1))]), np.vstack([ck, np.zeros((1, nkx))]),
               np.array([[dkk[0, 0], 0.0], [0.0, 0.0]]), T)
    cl = ct.feedback(P, K2, sign=-1)  # u = r - K y: the current i_c = -C(z) y
    ev = np.linalg.eigvals(cl.A)
    sa = complex(-zeta * wn, wn * math.sqrt(1 - zeta**2)) if zeta < 1 else complex(wn * (-zeta + math.sqrt(zeta**2 - 1)), 0)
    za = np.exp(sa * T)
    lev = ev[np.argmin(abs(ev - za))]
    s = np.log(lev) / T
    out.update(sample_rate_hz=fs, discretisation=rule, spectral_radius=float(max(abs(ev))),
               levitation_frequency_hz=abs(s.imag) / (2 * math.pi),
               levitation_damping_ratio=-s.real / abs(s))
    top = min(1000.0, 0.999 * fs / 2)
    hz = np.exp(np.linspace(0.0, math.log(top), 800))
    resp = ct.frequency_response(cl[1, 1], 2 * math.pi * hz)
    out.update(frequency_hz=hz.tolist(), magnitude_m_per_n=np.abs(np.ravel(resp.complex)).tolist())
    steps = math.ceil(10 * 2 * math.pi / wn * fs)
    every = max(1, -(-steps // STEP_POINTS))
    u = np.vstack([np.zeros(steps + 1), STEP_N * np.ones(steps + 1)])
    r = ct.forced_response(cl, T=np.arange(steps + 1) * T, U=u, return_x=True)
    x = r.states
    npx = A.shape[0]
    y = (Cy @ x[:npx])[0]
    cur = -(ck @ x[npx:] + dkk[0, 0] * y)[0]  # the DSP's command at each sample
    out.update(step_every=every, step_z_m=r.outputs[1][::every].tolist(), step_current_a=cur[::every].tolist())
    return out


print(json.dumps([case(p) for p in sys.argv[1:]], indent=1))
