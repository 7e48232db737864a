"""Independent check of a horizontal AMB rotor's loop at rest with the AMBs linearised where the
weight puts them (the reference of tests/suite/loaded_operating_point.rs).

The rotor (loaded_compressor.toml, read here with tomllib: stations, sections, disks, circuit,
PID gains, chain) is a plane Timoshenko beam of 2-node linear elements with reduced (1-point)
shear integration and consistent linear mass for translation (rho A) and rotation (rho I), disks
rigid at their node (mass and diametral inertia), free-free. Its weight: the mass and centre of
gravity of the FE mass matrix, shared by the two AMBs by the moment balance

    F_1 = W (z_2 - z_g)/(z_2 - z_1),   F_2 = W (z_g - z_1)/(z_2 - z_1),   W = m g,

the static control current i_s = F/k_i, and the loaded axis's negative stiffness from the
unsaturated differential law F = k[(i0+i)^2/(g-x)^2 - (i0-i)^2/(g+x)^2] at x = 0:

    dF/dx = 4 k (i0^2 + i_s^2)/g^3 = k_s (1 + (i_s/i0)^2),   dF/di = 4 k i0/g^2 = k_i.

Each plane's loop (the plane modes below 30 kHz, modal damping 2 zeta w on the elastic ones):
sensor lag -> PID (kp + ki/s + kd s/(1 + s/wd), wd = 10 kp/kd) by Tustin at the DSP rate ->
the computation delay tau (exact, inside the sample) -> zero-order hold -> amplifier lag -> AMB.
The one-sample transition matrix of that loop gives the spectral radius rho and the least
stable pole s = ln z / T (growth rate, frequency). The x plane carries no load (k_s), the y plane
the weight (k_s,y per AMB); the vertical variant has k_s on both.

Run:  python3 loaded_check.py loaded_compressor.toml > ../../fixtures/loaded_compressor.json
"""

import json
import sys
import tomllib

import numpy as np
import scipy.linalg as sla

GRAVITY = 9.80665
MU0 = 4e-7 * np.pi
MODE_LIMIT_HZ = 30000.0
ELEMENT_M = 0.002


def rotor(path):
    with open(path, "rb") as f:
        r = tomllib.load(f)
    mat = r["material"][0]
    amb = r["amb"][0]
    for a in r["amb"][1:]:
        assert all(a[k] == amb[k] for k in ("coil_turns", "pole_area", "air_gap", "bias_current"))
    pid, chain = r["controller"], r["controller"]["chain"]
    return {
        "rho": mat["density"], "E": mat["youngs_modulus"], "nu": mat["poisson_ratio"],
        "sections": [(s["length"], s["outer_diameter"]) for s in r["shaft"]],
        "disks": [disk(d, mat["density"]) for d in r["disk"]],
        "ambs": [a["z"] for a in r["amb"]],
        "sensors": [s["z"] for s in r["sensor"]],
        "circuit": (amb["coil_turns"], amb["pole_area"], amb["air_gap"], amb["bias_current"],
                    np.radians(amb["pole_angle_deg"])),
        "pid": (pid["kp"], pid["ki"], pid["kd"]),
        "fs": chain["sample_rate_hz"], "tau": chain["delay_s"],
        "wa": 2 * np.pi * chain["amplifier_bandwidth_hz"],
        "ws": 2 * np.pi * chain["sensor_bandwidth_hz"],
        "zeta": r["erom"]["damping_ratio"],
    }


def disk(d, rho):
    if "mass" in d:
        return d["z"], d["mass"], d["diametral_inertia"]
    w, do, di = d["width"], d["outer_diameter"], d["inner_diameter"]
    m = rho * np.pi * (do**2 - di**2) * w / 4
    return d["z"], m, m * (do**2 + di**2) / 16 + m * w**2 / 12


def mesh(r):
    length = sum(s[0] for s in r["sections"])
    cuts = np.cumsum([0.0] + [s[0] for s in r["sections"]])
    stations = sorted(set(list(cuts) + [d[0] for d in r["disks"]] + r["ambs"] + r["sensors"]))
    z = [0.0]
    for a, b in zip(stations[:-1], stations[1:]):
        n = max(1, int(np.ceil((b - a) / ELEMENT_M - 1e-9)))
        z += list(np.linspace(a, b, n + 1)[1:])
    assert abs(z[-1] - length) < 1e-12
    return np.array(z), cuts


def assemble(r):
    z, cuts = mesh(r)
    E, rho = r["E"], r["rho"]
    G = E / (2 * (1 + r["nu"]))
    kap = 6 * (1 + r["nu"]) / (7 + 6 * r["nu"])
    n = len(z)
    K = np.zeros((2 * n, 2 * n))
    M = np.zeros((2 * n, 2 * n))
    for e in range(n - 1):
        L, zm = z[e + 1] - z[e], 0.5 * (z[e] + z[e + 1])
        d = r["sections"][min(np.searchsorted(cuts, zm) - 1, len(r["sections"]) - 1)][1]
        ar, inertia = np.pi * d**2 / 4, np.pi * d**4 / 64
        idx = [2 * e, 2 * e + 1, 2 * e + 2, 2 * e + 3]
        kb = E * inertia / L * np.array([[0, 0, 0, 0], [0, 1, 0, -1], [0, 0, 0, 0], [0, -1, 0, 1]])
        gv = np.array([-1 / L, -0.5, 1 / L, -0.5])
        K[np.ix_(idx, idx)] += kb + kap * G * ar * L * np.outer(gv, gv)
        two = np.array([[2, 1], [1, 2]]) / 6 * L * rho
        M[np.ix_([idx[0], idx[2]], [idx[0], idx[2]])] += ar * two
        M[np.ix_([idx[1], idx[3]], [idx[1], idx[3]])] += inertia * two
    for zd, m, jd in r["disks"]:
        j = node(z, zd)
        M[2 * j, 2 * j] += m
        M[2 * j + 1, 2 * j + 1] += jd
    return z, K, M


def node(z, zz):
    j = int(np.argmin(abs(z - zz)))
    assert abs(z[j] - zz) < 1e-9
    return j


def mass_cg(z, M):
    """Mass and centre of gravity from the translation block of M (u = 1, u = z)."""
    mt = M[0::2, 0::2]
    one = np.ones(len(z))
    m = one @ mt @ one
    # The first moment needs the rotations of the rigid tilt u = z, theta = 1.
    tilt = np.zeros(2 * len(z))
    tilt[0::2], tilt[1::2] = z, 1.0
    trans = np.zeros(2 * len(z))
    trans[0::2] = 1.0
    return m, (trans @ M @ tilt) / m


def plane_plant(r, z, K, M, ks):
    """Plane plant, inputs the amplifier commands (per AMB), outputs the sensor-lag states."""
    w2, V = sla.eigh(K, M)
    f = np.sqrt(np.abs(w2)) / 2 / np.pi
    keep = np.where(f < MODE_LIMIT_HZ)[0]
    V, w = V[:, keep], np.sqrt(np.maximum(w2[keep], 0.0))
    n, na = len(keep), len(r["ambs"])
    ba = np.array([V[2 * node(z, za), :] for za in r["ambs"]]).T
    cs = np.array([V[2 * node(z, zs), :] for zs in r["sensors"]])
    damp = np.array([2 * r["zeta"] * wi if f[k] > 1.0 else 0.0 for k, wi in zip(keep, w)])
    N, A, g0, i0, alpha = r["circuit"]
    ki = MU0 * N**2 * A * i0 * np.cos(alpha) / g0**2
    nx = 2 * n + 2 * na
    a = np.zeros((nx, nx))
    a[:n, n:2 * n] = np.eye(n)
    a[n:2 * n, :n] = -np.diag(w**2) + ba @ np.diag(ks) @ ba.T
    a[n:2 * n, n:2 * n] = -np.diag(damp)
    a[n:2 * n, 2 * n:2 * n + na] = ba * ki
    a[2 * n:2 * n + na, 2 * n:2 * n + na] = -r["wa"] * np.eye(na)
    a[2 * n + na:, :n] = r["ws"] * cs
    a[2 * n + na:, 2 * n + na:] = -r["ws"] * np.eye(na)
    b = np.zeros((nx, na))
    b[2 * n:2 * n + na, :] = r["wa"] * np.eye(na)
    c = np.zeros((na, nx))
    c[:, 2 * n + na:] = np.eye(na)
    return a, b, c


def tustin_pid(r, na):
    kp, kint, kd = r["pid"]
    wd = 10 * kp / kd
    ac = np.array([[0.0, 0.0], [0.0, -wd]])
    bc = np.array([[1.0], [1.0]])
    cc = np.array([[kint, -kd * wd * wd]])
    dc = np.array([[kp + kd * wd]])
    t = 1 / r["fs"]
    m1 = np.linalg.inv(np.eye(2) - ac * t / 2)
    ad, bd, cd = m1 @ (np.eye(2) + ac * t / 2), m1 @ bc * t, cc @ m1
    dd = dc + cc @ m1 @ bc * t / 2
    blk = lambda x: sla.block_diag(*([x] * na))
    return blk(ad), blk(bd), blk(cd), blk(dd)


def hold(a, b, t):
    nx, nu = b.shape
    big = np.zeros((nx + nu, nx + nu))
    big[:nx, :nx], big[:nx, nx:] = a * t, b * t
    e = sla.expm(big)
    return e[:nx, :nx], e[:nx, nx:]


def sampled_loop(r, plant):
    """Spectral radius and least stable pole (growth 1/s, Hz) of the plane's DSP loop."""
    a, b, c = plant
    nx, na = b.shape
    t, tau = 1 / r["fs"], r["tau"]
    p2, g2 = hold(a, b, t - tau)
    p1, g1 = hold(a, b, tau)
    phi, gam0, gam1 = p2 @ p1, g2, p2 @ g1
    ak, bk, ck, dk = tustin_pid(r, na)
    nk = ak.shape[0]
    ux, uk = -dk @ c, -ck
    m = np.zeros((nx + na + nk, nx + na + nk))
    m[:nx, :nx] = phi + gam0 @ ux
    m[:nx, nx:nx + na] = gam1
    m[:nx, nx + na:] = gam0 @ uk
    m[nx:nx + na, :nx], m[nx:nx + na, nx + na:] = ux, uk
    m[nx + na:, :nx], m[nx + na:, nx + na:] = bk @ c, ak
    zs = np.linalg.eigvals(m)
    top = zs[np.argmax(np.abs(zs))]
    s = np.log(complex(top)) / t
    return {"spectral_radius": float(abs(top)), "growth_per_s": float(s.real),
            "frequency_hz": float(abs(s.imag) / 2 / np.pi)}


def main(path):
    r = rotor(path)
    z, K, M = assemble(r)
    mass, zg = mass_cg(z, M)
    (z1, z2), w = r["ambs"], mass * GRAVITY
    loads = np.array([w * (z2 - zg) / (z2 - z1), w * (zg - z1) / (z2 - z1)])
    N, A, g0, i0, alpha = r["circuit"]
    k = MU0 * N**2 * A * np.cos(alpha) / 4
    ki, ks = 4 * k * i0 / g0**2, 4 * k * i0**2 / g0**3
    i_s = loads / ki
    ks_y = ks * (1 + (i_s / i0) ** 2)
    out = {
        "mass_kg": mass, "cg_z_m": zg, "current_gain_n_a": ki, "negative_stiffness_n_m": ks,
        "load_n": loads.tolist(), "static_current_a": i_s.tolist(),
        "loaded_negative_stiffness_n_m": ks_y.tolist(),
        "centred": sampled_loop(r, plane_plant(r, z, K, M, [ks, ks])),
        "loaded": sampled_loop(r, plane_plant(r, z, K, M, ks_y)),
        "element_m": ELEMENT_M, "nodes": len(z),
    }
    json.dump(out, sys.stdout, indent=1)
    print()


if __name__ == "__main__":
    main(sys.argv[1])
