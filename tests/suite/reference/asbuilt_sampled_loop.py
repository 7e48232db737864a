"""Independent full-FE sampled closed loop of an example as built (reference values for
tests/suite/whole_rotor.rs): numpy FE of the Timoshenko beam (Friswell et al., Dynamics of
Rotating Machines, the closed-form cylindrical element with Cowper's shear coefficient), the
rings lumped at their nodes (mass, polar and diametral inertia from their geometry), modal
damping on every elastic free-free mode, the AMB force law f = k_i i + k_s x (on a horizontal rotor the y axes linearised where the weight
puts them: the static current of each AMB's share and the differential law there), and the DSP loop of
the file's [controller.chain]: per axis the law (the seed's sensor filter and lead-lag of eq. 27,
or the file's transfer function or PID) discretised by Tustin, the plant with the amplifier's and the
sensor's first-order lags held over one sample (exact ZOH), the delay a whole number of samples.
The lead-lag's gains are the design's tuned ones (inputs here, as a file's gains would be; the
test checks that they are the design's). No code of ambrotor is used.

The file's [[controller.notch_filter]] tables (then its [controller.low_pass], the same way: the
section w^2/(s^2 + 2 zeta w s + w^2)) run after the law of the AMBs they name: each the
second-order section (s^2 + 2 g zeta w s + w^2)/(s^2 + 2 zeta w s + w^2), zeta = width/(2 f),
g = 10^(-depth/20), its centre pre-warped (w_a = (2/T) tan(w T/2)) and mapped to z by substituting
s = (2/T)(z - 1)/(z + 1) into its polynomials (a digital biquad; no state space of the law).

Run:  python3 asbuilt_sampled_loop.py seed_rotor > ../../fixtures/whole_rotor_seed_sampled.json
      python3 asbuilt_sampled_loop.py ufu_amb_rig > ../../fixtures/whole_rotor_ufu_sampled.json
      python3 asbuilt_sampled_loop.py compressor > ../../fixtures/whole_rotor_compressor_sampled.json
"""

import json
import sys
import tomllib
from pathlib import Path

import numpy as np
import scipy.linalg as sl
import scipy.signal as ss

ROOT = Path(__file__).resolve().parents[3]
# An example's name, or the path of a rotor file (a copy of an example with notch filters).
FILE = Path(sys.argv[1]) if sys.argv[1].endswith(".toml") else ROOT / "examples" / f"{sys.argv[1]}.toml"
NAME = FILE.stem
# The design's tuned lead-lag gains of the seed example, A/m, AMB order (B2, B6).
GAINS = {"seed_rotor": [1156.3873642557687, 1327.457022667926]}.get(NAME)
SPEEDS_HZ = [float(v) for v in sys.argv[2].split(",")] if len(sys.argv) > 2 else [0.0, 200.0, 400.0]
CUTOFF_HZ = 1900.0  # compare the poles below this (the seed's sensor filter's poles sit at 2 kHz)

spec = tomllib.loads(FILE.read_text())
mat = {m["name"]: m for m in spec["material"]}

# Mesh: each section split evenly, then a node at every station.
stations = {0.0}
for d in spec["disk"]:
    stations.add(d["z"])
for a in spec["amb"]:
    stations.add(a["z"])
for s in spec["sensor"]:
    stations.add(s["z"])
stations.update(spec.get("erom", {}).get("stations", []))
elements = []  # (z0, z1, od, id, material)
z = 0.0
for sh in spec["shaft"]:
    L, n = sh["length"], sh["elements"]
    cuts = list(np.linspace(z, z + L, n + 1))
    cuts += [s for s in stations if z + 1e-9 < s < z + L - 1e-9]
    cuts = sorted(set(round(c, 12) for c in cuts))
    for a, b in zip(cuts[:-1], cuts[1:]):
        elements.append((a, b, sh["outer_diameter"], sh.get("inner_diameter", 0.0), mat[sh["material"]]))
    z += L
nodes = sorted(set([e[0] for e in elements] + [elements[-1][1]]))
nn = len(nodes)
n = 2 * nn


def node(zz):
    i = int(np.argmin(np.abs(np.array(nodes) - zz)))
    assert abs(nodes[i] - zz) < 1e-9, zz
    return i


M, K, Gp = np.zeros((n, n)), np.zeros((n, n)), np.zeros((n, n))
for (a, b, do, di, m) in elements:
    h = b - a
    rho, E, nu = m["density"], m["youngs_modulus"], m["poisson_ratio"]
    Gs = E / (2 * (1 + nu))
    A = np.pi * (do**2 - di**2) / 4
    I = np.pi * (do**4 - di**4) / 64
    r = di / do
    kap = 6 * (1 + nu) * (1 + r * r) ** 2 / ((7 + 6 * nu) * (1 + r * r) ** 2 + (20 + 12 * nu) * r * r)
    P = 12 * E * I / (kap * Gs * A * h * h) if spec.get("model", {}).get("shear", True) else 0.0
    k = E * I / ((1 + P) * h**3) * np.array(
        [[12, 6 * h, -12, 6 * h], [6 * h, (4 + P) * h * h, -6 * h, (2 - P) * h * h],
         [-12, -6 * h, 12, -6 * h], [6 * h, (2 - P) * h * h, -6 * h, (4 + P) * h * h]])
    m1, m2 = 312 + 588 * P + 280 * P * P, (44 + 77 * P + 35 * P * P) * h
    m3, m4 = 108 + 252 * P + 140 * P * P, -(26 + 63 * P + 35 * P * P) * h
    m5, m6 = (8 + 14 * P + 7 * P * P) * h * h, -(6 + 14 * P + 7 * P * P) * h * h
    mt = rho * A * h / (840 * (1 + P) ** 2) * np.array(
        [[m1, m2, m3, m4], [m2, m5, -m4, m6], [m3, -m4, m1, -m2], [m4, m6, -m2, m5]])
    r1, r2 = 36, (3 - 15 * P) * h
    r3, r4 = (4 + 5 * P + 10 * P * P) * h * h, (-1 - 5 * P + 5 * P * P) * h * h
    mr = rho * I / (30 * (1 + P) ** 2 * h) * np.array(
        [[r1, r2, -r1, r2], [r2, r3, -r2, r4], [-r1, -r2, r1, -r2], [r2, r4, -r2, r3]])
    i0 = 2 * node(a)
    s = slice(i0, i0 + 4)
    K[s, s] += k
    M[s, s] += mt + mr
    Gp[s, s] += 2 * mr

for d in spec["disk"]:
    if "mass" in d:  # a disk given by its mass and inertias (the compressor's impeller)
        mass, ip, idia = d["mass"], d["polar_inertia"], d["diametral_inertia"]
    else:
        rho = mat[d["material"]]["density"]
        do, di, w = d["outer_diameter"], d["inner_diameter"], d["width"]
        mass = rho * np.pi * (do**2 - di**2) * w / 4
        ip = mass * (do**2 + di**2) / 8
        idia = ip / 2 + mass * w * w / 12
    i = node(d["z"])
    M[2 * i, 2 * i] += mass
    M[2 * i + 1, 2 * i + 1] += idia
    Gp[2 * i + 1, 2 * i + 1] += ip

zeta = spec.get("erom", {}).get("damping_ratio", 0.0)
w2, phi = sl.eigh(K, M)
w = np.sqrt(np.clip(w2, 0, None))
C = np.zeros((n, n))
for r in range(2, n):  # the two rigid plane modes are undamped
    v = M @ phi[:, r]
    C += 2 * zeta * w[r] * np.outer(v, v)

mu0 = 4e-7 * np.pi
ambs = spec["amb"]
kis, kss = [], []
for a in ambs:
    if "current_gain" in a:  # an AMB given by its linearised coefficients
        kis.append(a["current_gain"])
        kss.append(a["negative_stiffness"])
        continue
    kf = mu0 * a["coil_turns"] ** 2 * a["pole_area"] * np.cos(np.radians(a["pole_angle_deg"])) / 4
    kis.append(4 * kf * a["bias_current"] / a["air_gap"] ** 2)
    kss.append(4 * kf * a["bias_current"] ** 2 / a["air_gap"] ** 3)
# A horizontal rotor hangs its weight W = m g (-y) on the two AMBs: their upward shares from the
# moment balance, F_1 = W (z_2 - z_g)/(z_2 - z_1), F_2 = W (z_g - z_1)/(z_2 - z_1), with the mass
# and first moment of this FE mass matrix (the rigid translation u = 1 and tilt u = z, theta = 1).
# The DSP holds the rotor at the centre with the static current i_s = F/k_i on the y axis, where
# the differential law F = k[(i0 + i)^2/(g - x)^2 - (i0 - i)^2/(g + x)^2] linearises to
#   |i_s| < i0:  dF/dx = 4 k (i0^2 + i_s^2)/g^3 = k_s (1 + (i_s/i0)^2),  dF/di = k_i
#   |i_s| >= i0: the other coil is off, F = k (i0 + |i_s|)^2/(g - x)^2:
#                dF/dx = 2 k (i0 + |i_s|)^2/g^3,  dF/di = 2 k (i0 + |i_s|)/g^2
# (an AMB given by its linearised coefficients keeps them: no bias to load). The x axes carry no
# static load; a vertical rotor none.
GRAVITY = 9.80665
ks_axes = [[k, k] for k in kss]  # (x, y) per AMB
ki_axes = [[k, k] for k in kis]
if spec.get("rotor", {}).get("orientation", "vertical") == "horizontal":
    assert len(ambs) == 2
    trans, tilt = np.zeros(n), np.zeros(n)
    trans[0::2] = 1.0
    tilt[0::2], tilt[1::2] = nodes, 1.0
    mass = trans @ M @ trans
    zg = (trans @ M @ tilt) / mass
    (z1, z2), weight = [a["z"] for a in ambs], mass * GRAVITY
    for a, share in zip(ambs, [weight * (z2 - zg) / (z2 - z1), weight * (zg - z1) / (z2 - z1)]):
        if "current_gain" in a:
            continue
        j = ambs.index(a)
        kf = mu0 * a["coil_turns"] ** 2 * a["pole_area"] * np.cos(np.radians(a["pole_angle_deg"])) / 4
        g0, i0 = a["air_gap"], a["bias_current"]
        i_s = share / kis[j]
        if abs(i_s) < i0:
            ks_axes[j][1] = 4 * kf * (i0 * i0 + i_s * i_s) / g0**3
        else:
            ks_axes[j][1] = 2 * kf * (i0 + abs(i_s)) ** 2 / g0**3
            ki_axes[j][1] = 2 * kf * (i0 + abs(i_s)) / g0**2
sensor_of = []  # the nearest sensor to each AMB
for a in ambs:
    sensor_of.append(min(spec["sensor"], key=lambda s: abs(s["z"] - a["z"]))["z"])

chain = spec["controller"].get("chain", {})
T = 1.0 / chain.get("sample_rate_hz", 10_000.0)  # ambrotor's documented default DSP rate
wa = 2 * np.pi * chain["amplifier_bandwidth_hz"] if "amplifier_bandwidth_hz" in chain else None
ws = 2 * np.pi * chain["sensor_bandwidth_hz"] if "sensor_bandwidth_hz" in chain else None
# The delay as whole samples and a fraction of one (the compressor's 50 us at 10 kHz is half a
# sample): over a sample the hold applies the command of d + 1 samples ago for the fraction, then
# that of d samples ago (the modified z-transform).
delay_samples = int(np.floor(chain.get("delay_s", 0.0) / T + 1e-9))
delay_fraction = chain.get("delay_s", 0.0) - delay_samples * T
if delay_fraction < 1e-12 * T:
    delay_fraction = 0.0
assert chain.get("discretisation", "tustin") == "tustin"


def law(a):
    """The continuous law of AMB `a` as a state space (A, B, C, D)."""
    own = spec["controller"].get("amb", {}).get(ambs[a]["name"])
    if own is not None:
        assert own["kind"] == "transfer"
        A, B, Cc, D = ss.tf2ss(own.get("gain", 1.0) * np.array(own["numerator"]), own["denominator"])
        return A, B, Cc, D
    if spec["controller"].get("kind") == "pid":
        return pid(spec["controller"])
    return lead_lag(GAINS[a])


def pid(c):
    """The file's PID, C(s) = kp + ki/s + kd s/(1 + s/wd), its derivative filter the file's or
    wd = 10 kp/kd (the textbook N = 10), as one continuous state space (A, B, C, D)."""
    kp, ki, kd = c.get("kp", 0.0), c.get("ki", 0.0), c.get("kd", 0.0)
    wd = 2 * np.pi * c["derivative_filter_hz"] if "derivative_filter_hz" in c else 10 * kp / kd
    num = np.polyadd(np.polymul([kp, ki], [1 / wd, 1]), [kd, 0, 0])
    return ss.tf2ss(num, np.polymul([1, 0], [1 / wd, 1]))


def lead_lag(gain):
    """Sensor filter (2 kHz, 0.7) then eq. 27 (alpha1 5.775, alpha2 3.224, T1 = T2 = 8 ms, no
    integral) as one continuous state space (A, B, C, D)."""
    wf, zf = 2 * np.pi * 2000.0, 0.7
    af = np.array([[0, 1], [-wf * wf, -2 * zf * wf]])
    bf = np.array([[0], [wf * wf]])
    cf = np.array([[1, 0]])
    a1, a2, t1, t2 = 5.775, 3.224, 0.008, 0.008
    al = np.array([[-1 / t1, 0], [(1 - a1) / t2, -1 / t2]])
    bl = np.array([[1 / t1], [a1 / t2]])
    cl = gain * np.array([[a2 * (1 - a1), 1 - a2]])
    dl = gain * a1 * a2
    A = np.block([[af, np.zeros((2, 2))], [bl @ cf, al]])
    B = np.vstack([bf, np.zeros((2, 1))])
    Cc = np.hstack([dl * cf, cl])
    return A, B, Cc, np.zeros((1, 1))


def tustin(A, B, Cc, D):
    nx = A.shape[0]
    I = np.eye(nx)
    Minv = np.linalg.inv(I - A * T / 2)
    Ad = Minv @ (I + A * T / 2)
    Bd = Minv @ B * T
    Cd = Cc @ Minv
    Dd = D + Cc @ Minv @ B * T / 2
    return Ad, Bd, Cd, Dd


def sampled_plant(speed_hz):
    """The sampled plant with its chain at `speed_hz`: (Phi, Gam, Cp, A, axes), states q, q_dot,
    amplifier currents, sensor outputs, delay registers; axes (AMB, plane) x axes first."""
    om = 2 * np.pi * speed_hz
    Z = np.zeros((n, n))
    M2 = np.block([[M, Z], [Z, M]])
    K2 = np.block([[K, Z], [Z, K]])
    C2 = np.block([[C, Z], [Z, C]]) + om * np.block([[Z, Gp], [-Gp, Z]])
    axes = [(a, p) for p in range(2) for a in range(len(ambs))]  # x axes then y axes
    na = len(axes)
    Bf = np.zeros((2 * n, na))  # force input per axis
    Cy = np.zeros((na, 2 * n))  # sensor per axis
    for j, (a, p) in enumerate(axes):
        ia = node(ambs[a]["z"])
        isn = node(sensor_of[a])
        Bf[p * n + 2 * ia, j] = 1.0
        Cy[j, p * n + 2 * isn] = 1.0
        K2[p * n + 2 * ia, p * n + 2 * ia] -= ks_axes[a][p]
    Minv = np.linalg.inv(M2)
    N = 2 * n
    # States: q, q_dot, amplifier currents, sensor outputs (with a sensor lag); input: current
    # commands; output: the measured displacements.
    nsen = na if ws else 0
    namp = na if wa else 0  # no amplifier states for an ideal amplifier
    nx = 2 * N + namp + nsen
    A = np.zeros((nx, nx))
    A[:N, N:2 * N] = np.eye(N)
    A[N:2 * N, :N] = -Minv @ K2
    A[N:2 * N, N:2 * N] = -Minv @ C2
    B = np.zeros((nx, na))
    force = Minv @ Bf @ np.diag([ki_axes[a][p] for a, p in axes])
    if wa:
        A[N:2 * N, 2 * N:2 * N + na] = force
        A[2 * N:2 * N + na, 2 * N:2 * N + na] = -wa * np.eye(na)
        B[2 * N:2 * N + na, :] = wa * np.eye(na)
    else:
        B[N:2 * N, :] = force
    if ws:
        A[2 * N + namp:, :N] = ws * Cy
        A[2 * N + namp:, 2 * N + namp:] = -ws * np.eye(na)
        Cp = np.hstack([np.zeros((na, 2 * N + namp)), np.eye(na)])
    else:
        Cp = np.hstack([Cy, np.zeros((na, N + namp))])
    E = sl.expm(np.block([[A, B], [np.zeros((na, nx + na))]]) * T)
    Phi, Gam = E[:nx, :nx], E[:nx, nx:]
    # A delay of d samples: a shift register of the commands before the hold (the plant takes
    # the oldest, the newest command enters the last).
    d = delay_samples
    if delay_fraction > 0.0:
        return fractional_delay(A, B, Cp, nx, na, d, delay_fraction) + (axes,)
    if d:
        nd = d * na
        Phi = np.block([[Phi, np.hstack([Gam, np.zeros((nx, (d - 1) * na))])],
                        [np.zeros((nd, nx)), np.eye(nd, k=na)]])
        Gam = np.vstack([np.zeros((nx, na)), np.zeros((nd - na, na)), np.eye(na)])
        Cp = np.hstack([Cp, np.zeros((na, nd))])
        A = sl.block_diag(A, np.zeros((nd, nd)))
    return Phi, Gam, Cp, A, axes


def held(A, B, h):
    """(e^{A h}, integral_0^h e^{A s} ds B)."""
    nx, nu = B.shape
    E = sl.expm(np.block([[A, B], [np.zeros((nu, nx + nu))]]) * h)
    return E[:nx, :nx], E[:nx, nx:]


def fractional_delay(A, B, Cp, nx, na, d, f):
    """The sampled plant with a delay of d samples and f seconds (0 < f < T): registers of the
    last d + 1 commands, newest first; x' = Phi x + G_new u[k-d] + G_old u[k-d-1]."""
    phi_f, gam_f = held(A, B, f)
    phi_r, gam_r = held(A, B, T - f)
    phi = phi_r @ phi_f
    g_old, g_new = phi_r @ gam_f, gam_r
    nr = (d + 1) * na
    Phi = np.zeros((nx + nr, nx + nr))
    Gam = np.zeros((nx + nr, na))
    Phi[:nx, :nx] = phi
    if d == 0:
        Gam[:nx] = g_new
    else:
        Phi[:nx, nx + (d - 1) * na:nx + d * na] = g_new
    Phi[:nx, nx + d * na:nx + nr] = g_old
    Gam[nx:nx + na] = np.eye(na)
    for j in range(1, d + 1):
        Phi[nx + j * na:nx + (j + 1) * na, nx + (j - 1) * na:nx + j * na] = np.eye(na)
    Cp = np.hstack([Cp, np.zeros((na, nr))])
    return Phi, Gam, Cp, sl.block_diag(A, np.zeros((nr, nr)))


def notch_biquad(nf):
    """The digital notch of one [[controller.notch_filter]] table: (numerator, denominator) in z,
    highest power first (module doc)."""
    f, width, depth = nf["frequency_hz"], nf["width_hz"], nf.get("depth_db", 40.0)
    zeta, g = width / (2 * f), 10 ** (-depth / 20)
    wa = 2 / T * np.tan(np.pi * f * T)
    c = 2 / T
    zm1, zp1 = np.array([1.0, -1.0]), np.array([1.0, 1.0])

    def mapped(two_zeta):
        return (c * c * np.polymul(zm1, zm1) + two_zeta * wa * c * np.polymul(zm1, zp1)
                + wa * wa * np.polymul(zp1, zp1))

    return mapped(2 * g * zeta), mapped(2 * zeta)


def low_pass_biquad(lp):
    """The digital low-pass of [controller.low_pass]: w_a^2 / (s^2 + 2 zeta w_a s + w_a^2), its
    corner pre-warped, mapped to z as a notch is: (numerator, denominator), highest power first."""
    f, zeta = lp["frequency_hz"], lp.get("damping_ratio", 2 ** -0.5)
    wa = 2 / T * np.tan(np.pi * f * T)
    c = 2 / T
    zm1, zp1 = np.array([1.0, -1.0]), np.array([1.0, 1.0])
    den = c * c * np.polymul(zm1, zm1) + 2 * zeta * wa * c * np.polymul(zm1, zp1) + wa * wa * np.polymul(zp1, zp1)
    return wa * wa * np.polymul(zp1, zp1), den


def digital_law(a):
    """The law of AMB `a` by Tustin, then its notch filters and low-pass, as one discrete state
    space."""
    Ad, Bd, Cd, Dd = tustin(*law(a))
    sections = [notch_biquad(nf) for nf in spec["controller"].get("notch_filter", [])
                if nf.get("amb", ambs[a]["name"]) == ambs[a]["name"]]
    if "low_pass" in spec["controller"]:
        sections.append(low_pass_biquad(spec["controller"]["low_pass"]))
    for section in sections:
        An, Bn, Cn, Dn = ss.tf2ss(*section)
        # Series: the law's output drives the notch.
        Ad = np.block([[Ad, np.zeros((Ad.shape[0], An.shape[0]))], [Bn @ Cd, An]])
        Bd = np.vstack([Bd, Bn @ Dd])
        Cd = np.hstack([Dn @ Cd, Cn])
        Dd = Dn @ Dd
    return Ad, Bd, Cd, Dd


def sampled_loop(speed_hz):
    Phi, Gam, Cp, A, axes = sampled_plant(speed_hz)
    laws = [digital_law(a) for a, _ in axes]
    nc = sum(l[0].shape[0] for l in laws)
    Ak = sl.block_diag(*[l[0] for l in laws])
    Bk = sl.block_diag(*[l[1] for l in laws])
    Ck = sl.block_diag(*[l[2] for l in laws])
    Dk = sl.block_diag(*[l[3] for l in laws])
    # i = -(Ck xc + Dk y), y = Cp x.
    top = np.hstack([Phi - Gam @ Dk @ Cp, -Gam @ Ck])
    bot = np.hstack([Bk @ Cp, Ak])
    assert nc == Ak.shape[0]
    return np.vstack([top, bot]), np.linalg.eigvals(A)


# The FE modes above the Nyquist frequency (up to 10^6 rad/s and beyond on this mesh) are
# sampled too: their poles fold to |Im ln z / T| < pi / T, some below the cut-off, decaying at
# zeta w. They are not poles of the modes below the cut-off (the loop barely moves them) and
# differ between meshes: the poles within 1 % of the fold of an open-loop plant pole above the
# Nyquist frequency (at that speed) are left out of the comparison.
nyquist = np.pi / T


def aliased(l, plant_poles):
    fast = plant_poles[np.abs(plant_poles.imag) > nyquist]
    folds = np.log(np.exp(fast * T)) / T
    d = np.abs(np.abs(folds.real - l.real) + 1j * (np.abs(folds.imag) - abs(l.imag)))
    return folds.size > 0 and np.min(d) < 1e-2 * abs(l)


if __name__ == "__main__":
    poles = []
    least = None
    for s in SPEEDS_HZ:
        loop, plant_poles = sampled_loop(s)
        z = np.linalg.eigvals(loop)
        lam = np.log(z.astype(complex)) / T
        keep = [(l.real, l.imag) for l in lam
                if l.imag >= 0 and 1e-6 < abs(l) < 2 * np.pi * CUTOFF_HZ
                and not aliased(l, plant_poles)]
        poles.append(keep)
        # The least damped pole of the loop. A PID without integral action keeps the script's
        # integrator state, uncontrollable at z = 1 (lambda = 0): left out here and above.
        k = int(np.argmax(np.where(np.abs(lam) > 1e-6, np.abs(z), 0.0)))
        if s == SPEEDS_HZ[-1]:
            l = lam[k]
            least = {"speed_hz": s, "radius": float(abs(z[k])), "frequency_hz": float(abs(l.imag) / (2 * np.pi)),
                     "damping_ratio": float(-l.real / abs(l))}

    print(json.dumps({
        "rotor": f"examples/{NAME}.toml",
        "gains_a_per_m": GAINS,
        "sample_time_s": T,
        "cutoff_hz": CUTOFF_HZ,
        "speeds_hz": SPEEDS_HZ,
        "fe_nodes": nn,
        "poles": poles,
        "least_damped_at_top": least,
    }, indent=1))
