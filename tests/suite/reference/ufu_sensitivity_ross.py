"""Closed-loop sensitivity of the UFU AMB test rig from ROSS's own model (reference values for
tests/suite/ufu_amb_rig.rs and BENCHMARKS.md, section "UFU rig sensitivity vs ROSS").

Run with ROSS 3.1.0, python-control 0.10.2, scipy (Python >= 3.13):
    python ufu_sensitivity_ross.py                    # frequency-domain references (minutes)
    python ufu_sensitivity_ross.py --ross-chirp       # ROSS's own run_amb_sensitivity (12 min)
    python ufu_sensitivity_ross.py --reference-chirp  # ROSS's chirp estimator on the exact loop

The structure is ROSS's: M, K, G of `rotor_example_amb_complex_controllers(ambs=False)`
(52 shaft elements, 19 disks, 6 DOF per node), rebuilt without the shaft's proportional damping
(alpha = 2.5, beta = 1e-4) exactly as ufu_free_free_ross.py does; the damped variant keeps
ROSS's own C = alpha M + beta K of the shaft. AMBs at nodes 12 and 43, force on the x and y
DOF of the node, sensors collocated (ROSS's sensor_node defaults to n).

Loop (every axis closed, per-axis SISO controller): the AMB force is `f = k_i i + k_f x`,
`i = -C(s) e`, `e = y + d` (the excitation `d` added to the sensor signal at the controller
input: both ROSS's `apply_sensitivity_disturbance` and ISO 14839-3, which is where ambrotor
breaks the loop), and the sensitivity of axis k is `S_kk = e_k / d_k = [(I + P Kc)^-1]_kk`,
`P(jw) = k_i B^T (K - k_f B B^T - w^2 M + jw (C + Omega G))^-1 B`.

Three parameter sets on that structure:
  * "ross": ROSS 3.1.0 as its time simulation runs it: k_i = 55.73 N/A (nw = 138,
    ag = 470.3e-6 m^2), ROSS's c_13, c_24 (they contain 0.0062^2 and 0.0046^2), and
    `F = ki u + ks x` with ROSS's ks = -129.0 kN/m (compute_amb_controller), i.e. k_f < 0:
    the magnet acts as a +129 kN/m *restoring* spring in ROSS's time domain, whereas ROSS's
    frequency-domain bearing coefficients (k_eq = ks + ki C) make it destabilising.
  * "ross_physical": the same numbers with the destabilising sign (k_f = +129.0 kN/m).
  * "file": examples/ufu_amb_rig.toml: k_i = 111.47 N/A (276 turns, 235.15 mm^2), k_f = +258.0
    kN/m (destabilising), c_13 and c_24 with a single 0.0062 / 0.0046 factor.
and two structural models: the full FE ("full") and its free-free modal truncation to the rigid
modes and the first `n` elastic modes per plane ("modal<n>"), which is what ambrotor's EROM is.
The 45-degree sensor frame of ROSS (sensors_axis_rotation) does not change S_kk: the rotor is
axisymmetric and both axes of an AMB have the same controller (checked below, S_vv = S_xx).
"""

import sys
import warnings

warnings.filterwarnings("ignore")
import numpy as np
import scipy.linalg as sl
import control as ct
import ross as rs
from ross.bearings.magnetic.amb_models import rotor_example_amb_complex_controllers

PI = np.pi
base = rotor_example_amb_complex_controllers(ambs=True)
ambs = list(base.bearing_elements)
shaft_undamped = [
    rs.ShaftElement(
        L=e.L, idl=e.idl, odl=e.odl, material=e.material,
        shear_effects=True, rotary_inertia=True, gyroscopic=True,
    )
    for e in base.shaft_elements
]
rotor = rs.Rotor(shaft_elements=shaft_undamped, disk_elements=base.disk_elements)
rotor_damped = rotor_example_amb_complex_controllers(ambs=False)
nd = rotor.number_dof
M, K, G = rotor.M(0), rotor.K(0), rotor.G()
C_damped = rotor_damped.C(0)
assert np.allclose(rotor_damped.M(0), M) and np.allclose(rotor_damped.K(0), K)

# Lateral DOF only (x, y, alpha, beta of each node); axial and torsion are decoupled.
lat = np.array([n * nd + j for n in range(rotor.nodes[-1] + 1) for j in (0, 1, 3, 4)])
oth = np.setdiff1d(np.arange(rotor.ndof), lat)
for A in (M, K, G, C_damped):
    assert np.abs(A[np.ix_(lat, oth)]).max() <= 1e-12 * np.abs(A).max()
M, K, G, C_damped = (A[np.ix_(lat, lat)] for A in (M, K, G, C_damped))
pos = {int(d): i for i, d in enumerate(lat)}
nodes = [a.n for a in ambs]
axes = [(n, d) for n in nodes for d in (0, 1)]  # AMB1 x, AMB1 y, AMB2 x, AMB2 y
B = np.zeros((len(lat), 4))
for k, (n, d) in enumerate(axes):
    B[pos[n * nd + d], k] = 1.0

ki_ross, ks_ross = ambs[0].ki, ambs[0].ks
c_ross = [a.get_analog_controller() for a in ambs]


def tf_file():
    s = ct.tf("s")
    w = lambda f: 2 * PI * f
    c13 = (1e6 * 0.0062 * 0.4 * (s + 46) / s * (400 / 77) * (s + w(77)) / (s + w(400))
           * (409 / 124) * (s + w(124)) / (s + w(409))
           * ct.tf([1, 371.964570185032, 5404595.37003653], [1, 1301.87599564761, 3095107.94018162])
           * ct.tf([1, 282.743338823081, 22206609.9024511], [1, 1337.06183336782, 17458343.225087]))
    c24 = (1e6 * 0.0046 * 2 * (s + 35) / s * (75 / 25) * (s + w(25)) / (s + w(75))
           * (1690 / 260) * (s + w(260)) / (s + w(1690))
           * ct.tf([1, 1468.38040628787, 3206634.46991393], [1, 931.168062524015, 3206634.46991393])
           * ct.tf([1, 1357.16802635079, 6316546.81669719], [1, 1240.30077963725, 8720782.44880256]))
    return [c13, c24]


MU0 = 4e-7 * PI
alpha = 0.392
ki_file = MU0 * 276.0**2 * 235.15e-6 * 1.0 * np.cos(alpha) / 0.432e-3**2
ks_file = ki_file * 1.0 / 0.432e-3
PARAMS = {
    "ross": (ki_ross, ks_ross, c_ross),
    "ross_physical": (ki_ross, -ks_ross, c_ross),
    "file": (ki_file, ks_file, tf_file()),
}


def structure(model):
    """(M, K, G, C, B) of the full FE or of its modal truncation 'modal<n>'."""
    if model == "full":
        return M, K, G, C_damped, B
    n_el = int(model[5:])
    w2, V = sl.eigh(K, M)
    keep = 4 + 2 * n_el  # 4 lateral rigid modes (2 per plane), then n_el x/y pairs
    assert w2[3] < 1.0 and w2[4] > 1e3 and abs(w2[keep - 1] / w2[keep] - 1) > 1e-3
    V = V[:, :keep]
    return V.T @ M @ V, V.T @ K @ V, V.T @ G @ V, V.T @ C_damped @ V, V.T @ B


def ctrl_fr(c_list, w):
    out = []
    for c in c_list:
        num, den = np.array(c.num[0][0]), np.array(c.den[0][0])
        out.append(np.polyval(num, 1j * w) / np.polyval(den, 1j * w))
    return out  # per AMB


def sensitivity(params, model, speed_hz, hz, damped=False, rotate=0.0, delay_s=0.0):
    """S_kk of the 4 axes over hz (every loop closed), in a sensor frame rotated by `rotate`;
    `delay_s` delays the whole AMB force (k_f x and k_i i) as ROSS's Newmark loop does (the force
    of step n from the displacement of step n - 1)."""
    ki, kf, cs = params
    m, k, g, c, b = structure(model)
    om = 2 * PI * speed_hz
    cd = c if damped else 0 * c
    R = np.array([[np.cos(rotate), np.sin(rotate)], [-np.sin(rotate), np.cos(rotate)]])
    T = sl.block_diag(R, R)  # v = T x (ROSS: v = x cos + y sin, w = -x sin + y cos)
    S = np.zeros((4, len(hz)), dtype=complex)
    for i, f in enumerate(hz):
        w = 2 * PI * f
        lag = np.exp(-1j * w * delay_s)
        z = k - kf * lag * b @ b.T - w * w * m + 1j * w * (cd + om * g)
        p = ki * lag * b.T @ np.linalg.solve(z, b)
        cf = ctrl_fr(cs, w)
        kc = np.diag([cf[0], cf[0], cf[1], cf[1]])
        # in the rotated frame: measured v = T y, force x-frame = T^T (k_i * i_v)
        pv = T @ p @ T.T
        S[:, i] = np.diag(np.linalg.inv(np.eye(4) + pv @ kc))
    return S


def loop_parts(params, model, speed_hz, damped=False):
    """The state-space plant (currents -> sensor displacements) and the block-diagonal controller."""
    ki, kf, cs = params
    m, k, g, c, b = structure(model)
    n = m.shape[0]
    om = 2 * PI * speed_hz
    cd = c if damped else 0 * c
    minv = np.linalg.inv(m)
    a = np.block([[np.zeros((n, n)), np.eye(n)],
                  [-minv @ (k - kf * b @ b.T), -minv @ (cd + om * g)]])
    plant = ct.ss(a, np.vstack([np.zeros((n, 4)), minv @ b * ki]),
                  np.hstack([b.T, np.zeros((4, n))]), np.zeros((4, 4)))
    kc = ct.append(*[ct.ss(cs[0]), ct.ss(cs[0]), ct.ss(cs[1]), ct.ss(cs[1])])
    return plant, kc


def closed_loop_stable(params, model, speed_hz, damped=False):
    plant, kc = loop_parts(params, model, speed_hz, damped)
    cl = ct.feedback(plant, kc, sign=-1)
    return np.max(np.real(cl.poles()))


def peak(params, model, speed_hz, axis, damped=False, grid=None, delay_s=0.0):
    """Peak |S_kk| and its frequency: the largest point of a 1500-point log grid (1 Hz-2 kHz,
    ambrotor's default), then refined by a bounded search between its neighbours."""
    from scipy.optimize import minimize_scalar

    hz = np.logspace(0, np.log10(2000), 1500) if grid is None else grid
    s = np.abs(sensitivity(params, model, speed_hz, hz, damped, delay_s=delay_s)[axis])
    i = int(np.argmax(s))
    lo, hi = hz[max(i - 1, 0)], hz[min(i + 1, len(hz) - 1)]
    f = lambda x: -abs(
        sensitivity(params, model, speed_hz, np.array([x]), damped, delay_s=delay_s)[axis, 0])
    r = minimize_scalar(f, bounds=(lo, hi), method="bounded", options={"xatol": 1e-7})
    return (-r.fun, r.x) if -r.fun >= s[i] else (s[i], hz[i])


if __name__ == "__main__" and len(sys.argv) == 1:
    print("ross", rs.__version__, "control", ct.__version__)
    print(f"k_i ROSS {ki_ross!r} N/A, ks ROSS {ks_ross!r} N/m; file k_i {ki_file!r}, k_s {ks_file!r}")
    print("ROSS c_13(inf), c_24(inf):", [float(c.num[0][0][0] / c.den[0][0][0]) for c in c_ross])
    # Spot values for the Rust test: 1e-6-precise |S_kk| at fixed frequencies, AMB1 x and AMB2 x.
    spot_hz = np.array([10.0, 50.0, 100.0, 206.5, 300.0, 607.4, 1000.0])
    for name in ("file", "ross"):
        for model in ("modal2", "modal4", "full"):
            for speed in (0.0, 100.0):
                s = sensitivity(PARAMS[name], model, speed, spot_hz)
                print(f"spot {name} {model} speed {speed} Hz")
                for f, a, b in zip(spot_hz, s[0], s[2]):
                    print(f"   {f:7.1f} Hz  |S| AMB1_x {abs(a):.12f}  AMB2_x {abs(b):.12f}")
    # Peaks (grid + refinement), axes AMB1 x and AMB2 x (y equals x by symmetry).
    cases = [("file", m, sp, False) for m in ("modal2", "modal4", "full") for sp in (0.0, 100.0)]
    cases += [("file", "full", sp, True) for sp in (0.0, 100.0)]
    cases += [("ross", m, sp, d) for m in ("modal2", "full") for sp in (0.0, 100.0)
              for d in (False, True)]
    cases += [("ross_physical", "full", 0.0, d) for d in (False, True)]
    for name, model, speed, damped in cases:
        st = closed_loop_stable(PARAMS[name], model, speed, damped)
        line = [f"{name:13s} {model:6s} {speed:5.0f} Hz damped={damped!s:5s} "
                f"max Re(pole) {st:10.3f} 1/s"]
        for k in (0, 2):
            a, f = peak(PARAMS[name], model, speed, k, damped)
            line.append(f"{['AMB1_x', '', 'AMB2_x'][k]} {a:.12f} = {20*np.log10(a):7.3f} dB @ {f:.8f} Hz")
        print(" | ".join(line), flush=True)
    # The 45-degree frame of ROSS does not change S_kk.
    s0 = sensitivity(PARAMS["file"], "modal2", 100.0, spot_hz)
    s45 = sensitivity(PARAMS["file"], "modal2", 100.0, spot_hz, rotate=0.78539816)
    print("max |S_vv - S_xx| (45 deg frame, 100 Hz spin):", np.abs(s0 - s45).max())
if __name__ == "__main__" and "--ross-chirp" in sys.argv:
    if True:
        # ROSS's own run_amb_sensitivity, on ROSS's own rotor (shaft damping included).
        import time
        r = rotor_example_amb_complex_controllers()
        for speed_hz, fmax, tmax in [(0.0, 150.0, 2.0)]:
            t0 = time.time()
            res = r.run_amb_sensitivity(speed=2 * PI * speed_hz, t_max=tmax, dt=1e-4,
                                        disturbance_max_frequency=fmax, verbose=0)
            f = res.sensitivities_frequencies
            for tag in res.sensitivities_abs:
                for ax in ("x", "y"):
                    a = np.asarray(res.sensitivities_abs[tag][ax])
                    band = (f > 0.5) & (f <= fmax)
                    i = np.argmax(np.where(band, a, 0))
                    print(f"run_amb_sensitivity speed {speed_hz} Hz, chirp to {fmax} Hz, "
                          f"{tmax} s: {tag} {ax}: max_abs {res.max_abs_sensitivities[tag][ax]:.4f}"
                          f" ({20*np.log10(res.max_abs_sensitivities[tag][ax]):.3f} dB),"
                          f" in band peak {a[i]:.4f} ({20*np.log10(a[i]):.3f} dB) at {f[i]:.2f} Hz")
            print("time", time.time() - t0)


def chirp_of_reference(params, model, speed_hz, damped, axis, t_max=2.0, dt=1e-4, fmax=150.0):
    """ROSS's estimator on the exact continuous loop: the closed loop `S_kk` (python-control)
    driven by ROSS's chirp (same arguments as run_amb_sensitivity), then ROSS's
    compute_freq_resp on (e, d). Isolates the chirp/FFT estimation from ROSS's time stepping.
    (On the full model python-control's forced_response returns NaN; "modal4" is within
    0.01 dB of it at these 30-40 Hz peaks.)"""
    from scipy.signal import chirp
    from ross.utils import compute_freq_resp

    plant, kc = loop_parts(params, model, speed_hz, damped)
    s_sys = ct.feedback(ct.ss(np.zeros((0, 0)), np.zeros((0, 4)), np.zeros((4, 0)), np.eye(4)),
                        plant * kc, sign=-1)
    t = np.arange(0, t_max, dt)
    d = 10e-6 * chirp(t, f0=0.001, f1=fmax, t1=float(t[-1]), method="logarithmic", phi=-90)
    u = np.zeros((4, len(t)))
    u[axis] = d
    e = ct.forced_response(s_sys, t, u).outputs[axis]
    f, h_abs, _, _, _ = compute_freq_resp(t, e, d)
    band = (f > 0.5) & (f <= fmax)
    i = int(np.argmax(np.where(band, h_abs, 0)))
    return h_abs[i], f[i]


def ross_scheme(params, model, axis, t_max=2.0, dt=1e-4, fmax=150.0):
    """ROSS's run_amb_sensitivity re-enacted on `model` (damped, at rest): average-acceleration
    Newmark whose right-hand side at step n is the AMB force from the displacement of step n-1
    (ROSS's _converge_simple_newmark passes disp_resp=y0), the controller Tustin-discretised at
    dt (build_controller), F = k_i u + k_f x, e = y + d, then ROSS's compute_freq_resp."""
    from scipy.signal import chirp
    from ross.utils import compute_freq_resp

    ki, kf, cs = params
    m, k, g, c, b = structure(model)
    t = np.arange(0, t_max, dt)
    d = 10e-6 * chirp(t, f0=0.001, f1=fmax, t1=float(t[-1]), method="logarithmic", phi=-90)
    ctl = []
    for j in range(4):
        z = ct.ss(ct.sample_system(cs[j // 2], dt, method="tustin"))
        ctl.append([np.asarray(z.A), np.asarray(z.B), np.asarray(z.C), np.asarray(z.D),
                    np.zeros((z.A.shape[0], 1))])
    gam, bet = 0.5, 0.25
    jac_inv = np.linalg.inv(m + gam * dt * c + bet * dt * dt * k)
    n = m.shape[0]
    y, yd, ydd = np.zeros(n), np.zeros(n), np.zeros(n)
    exc, dist = [0.0], [0.0]
    for i in range(1, len(t)):
        meas = b.T @ y
        force = np.zeros(4)
        for j in range(4):
            e = meas[j] + (d[i] if j == axis else 0.0)
            if j == axis:
                exc.append(d[i])
                dist.append(e)
            A_, B_, C_, D_, xc = ctl[j]
            u = (C_ @ xc + D_ * (-e)).item()
            ctl[j][4] = A_ @ xc + B_ * (-e)
            force[j] = ki * u + kf * meas[j]
        yd_p = yd + (1 - gam) * dt * ydd
        y_p = y + dt * yd + (0.5 - bet) * dt * dt * ydd
        ydd = jac_inv @ (b @ force - c @ yd_p - k @ y_p)
        yd = yd_p + gam * dt * ydd
        y = y_p + bet * dt * dt * ydd
    f, h_abs, _, _, _ = compute_freq_resp(t, np.array(dist), np.array(exc))
    band = (f > 0.5) & (f <= fmax)
    i = int(np.argmax(np.where(band, h_abs, 0)))
    return h_abs[i], f[i]


if __name__ == "__main__" and "--reference-chirp" in sys.argv:
    for model, damped in (("modal4", True),):
        for k in (0, 2):
            pd, fd = peak(PARAMS["ross"], "full", 0.0, k, True, delay_s=1e-4)
            print(f"ross full damped axis {k}, AMB force delayed one Newmark step (1e-4 s): exact "
                  f"peak {20*np.log10(pd):.3f} dB at {fd:.2f} Hz", flush=True)
            a, f = chirp_of_reference(PARAMS["ross"], model, 0.0, damped, k)
            p, fp = peak(PARAMS["ross"], model, 0.0, k, damped)
            print(f"ross {model} damped={damped} axis {k}: exact peak {20*np.log10(p):.3f} dB at "
                  f"{fp:.2f} Hz; ROSS's chirp estimator on it: {a:.4f} ({20*np.log10(a):.3f} dB) "
                  f"at {f:.2f} Hz", flush=True)
            a, f = ross_scheme(PARAMS["ross"], model, k)
            print(f"ross {model} damped axis {k}: ROSS's time scheme re-enacted, then its estimator: "
                  f"{a:.4f} ({20*np.log10(a):.3f} dB) at {f:.2f} Hz", flush=True)
