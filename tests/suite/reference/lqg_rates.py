"""Independent PID + LQG of the DSP rebuilt at a sample rate from its continuous problem, closed
around the numpy FE rotor with its chain at that rate (reference values for
tests/suite/lqg_rates.rs).

Input: the continuous problem ambrotor's design solves at 400 Hz (tests/suite/lqg_rates.rs,
`dump_the_dsp_problems`: the DSP's law (A_c, B_c, C_c, D_c) and its plant part (A_p, B_i, C_p)
on the EROM, the LQ weights Q, R, the noise intensities W, V and the degree of stability alpha;
all independent of the rate). Here, at the rate asked for (T = 1 / rate):
- the law by Tustin (asbuilt_sampled_loop.tustin), the plant part by ZOH (scipy expm);
- the DSP's LQ: z = (x_c, x_p), F = [Phi_c, -Gam_c C_p; Gam_p C_d, Phi_p - Gam_p D_d C_p],
  G = [Gam_c; Gam_p D_d], K from scipy's DARE (F, G, Q T, R T);
- the Kalman predictor: W_d = int_0^T e^{A tau} W e^{A^T tau} dtau (Van Loan), V_d = V / T,
  the dual DARE of e^{alpha T} Phi_p, L_d = its gain / e^{alpha T}; Phi_o = Phi_p - L_d C_p,
  Gamma_o = [Gam_p, L_d];
- the controller stepped as the C export steps it (asbuilt_dsp_loop.dsp) and closed with the FE
  rotor, the chain and the delay at that rate (asbuilt_dsp_loop.loop); its largest |z| (plant
  modes above the Nyquist frequency seen aliased left out) and that pole's frequency and damping.
Only the continuous problem comes from ambrotor; it also carries ambrotor's K and L_d at the rate
it was dumped at, compared here (relative Frobenius norm of the plant-state part K_p and of L_d).

Run:  cargo test --release --test suite lqg_rates::dump_the_dsp_problems -- --ignored
      python3 lqg_rates.py > ../../fixtures/lqg_rates.json
"""

import json
import os
import re
import sys
from pathlib import Path

import numpy as np
import scipy.linalg as sl

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[2]
DUMPS = ROOT / "target" / "lqg_rates"
RATES = {"seed_rotor": [20000.0, 25000.0, 30000.0, 35000.0, 40000.0],
         "ufu_amb_rig": [20000.0, 25000.0, 30000.0, 35000.0, 40000.0]}


def one(name, rate_hz):
    """Runs this script on `name` at `rate_hz` in a child process (the FE modules read the
    rate from the rotor file at import)."""
    import subprocess
    out = subprocess.run([sys.executable, __file__, name, str(rate_hz)], check=True,
                         capture_output=True, text=True).stdout
    return json.loads(out)


def child(name, rate_hz):
    text = (ROOT / "examples" / f"{name}.toml").read_text()
    text, n = re.subn(r"(?m)^sample_rate_hz\s*=.*$", f"sample_rate_hz = {rate_hz!r}", text)
    assert n >= 1
    tmp = ROOT / "target" / "lqg_rates" / f"{int(rate_hz)}"
    tmp.mkdir(parents=True, exist_ok=True)
    toml = tmp / f"{name}.toml"
    toml.write_text(text)
    sys.argv = [sys.argv[0], str(toml), str(tmp)]
    sys.path.insert(0, str(HERE))
    import asbuilt_dsp_loop as dsp  # noqa: E402
    fe = dsp.fe
    T = fe.T
    assert abs(T * rate_hz - 1.0) < 1e-12
    p = json.loads((DUMPS / f"{name}_x1.json").read_text())
    m = {k: np.array(p[k], dtype=float) for k in
         ["a_c", "b_c", "c_c", "d_c", "a_p", "b_i", "c_p", "q", "r", "w", "v"]}
    pc, gc, cd, dd = fe.tustin(m["a_c"], m["b_c"], m["c_c"], m["d_c"])
    ap, bi, cp = m["a_p"], m["b_i"], m["c_p"]
    nc, n_p, na = pc.shape[0], ap.shape[0], bi.shape[1]
    e = sl.expm(np.block([[ap, bi], [np.zeros((na, n_p + na))]]) * T)
    phi, gam = e[:n_p, :n_p], e[:n_p, n_p:]
    f = np.block([[pc, -gc @ cp], [gam @ cd, phi - gam @ dd @ cp]])
    g = np.vstack([gc, gam @ dd])
    qt, rt = m["q"] * T, m["r"] * T
    x = sl.solve_discrete_are(f, g, qt, rt)
    k = np.linalg.solve(rt + g.T @ x @ g, g.T @ x @ f)
    vl = sl.expm(np.block([[-ap, m["w"]], [np.zeros((n_p, n_p)), ap.T]]) * T)
    wd = vl[n_p:, n_p:].T @ vl[:n_p, n_p:]
    wd = 0.5 * (wd + wd.T)
    vd = m["v"] / T
    grow = np.exp(p["alpha"] * T)
    a_dual, b_dual = grow * phi.T, cp.T
    y = sl.solve_discrete_are(a_dual, b_dual, wd, vd)
    l_d = np.linalg.solve(vd + b_dual.T @ y @ b_dual, b_dual.T @ y @ a_dual).T / grow
    c = {"kind": "lqg", "n_axes": na, "n_controller": nc, "n_plant": n_p, "axes": p["axes"],
         "phi_c": pc.ravel().tolist(), "gamma_c": gc.ravel().tolist(),
         "c_c": cd.ravel().tolist(), "d_c": dd.ravel().tolist(),
         "k": [k.ravel().tolist()], "phi_o": [(phi - l_d @ cp).ravel().tolist()],
         "gamma_o": [np.hstack([gam, l_d]).ravel().tolist()]}
    mat, plant_poles = dsp.loop(c, 0, p["speed_hz"])
    s = dsp.summary(np.linalg.eigvals(mat), T, plant_poles)
    out = {"sample_rate_hz": rate_hz, "radius": s["radius"],
           "growth_per_s": float(np.log(s["radius"]) / T),
           "frequency_hz": s["frequency_hz"], "damping_ratio": s["damping_ratio"],
           "least_damped": s["least_damped"]}
    for factor in [1, 2]:
        ours = DUMPS / f"{name}_x{factor}.json"
        q = json.loads(ours.read_text())
        if abs(q["sample_rate_hz"] - rate_hz) < 1e-9 * rate_hz:
            k_rs, l_rs = np.array(q["k"]), np.array(q["l_d"])
            rel = lambda a, b: float(np.linalg.norm(a - b) / np.linalg.norm(b))  # noqa: E731
            out["k_p_rel_diff"] = rel(k[:, nc:], k_rs[:, nc:])
            out["l_d_rel_diff"] = rel(l_d, l_rs)
            out["ambrotor_growth_per_s"] = q["growth_per_s"]
    print(json.dumps(out))


if __name__ == "__main__":
    if len(sys.argv) == 3:
        child(sys.argv[1], float(sys.argv[2]))
    else:
        os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
        res = {name: {"speed_hz": 400.0, "rates": [one(name, r) for r in rates]}
               for name, rates in RATES.items()}
        print(json.dumps(res, indent=1))
