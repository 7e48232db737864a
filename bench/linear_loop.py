"""The linear sampled AMB loop of a rotor file at one speed, as the peers of the run-up integrate it.

Plant: `ambrotor statespace ROTOR --amb --analytic --speed S --json` (the linear EROM on its
AMBs, currents in, sensors out), discretised by zero-order hold at the controller's sample time
(scipy `cont2discrete`). Controller: the exported DSP difference equations
(`ambrotor export-controller ROTOR --controller C`), per sample, as `sim::controller` runs them:

    e   = -(y + K_c x_c + K_p x_p)        (K = 0 for PID; x_p the plant state for LQ, the
                                            estimate x_o for LQG)
    i   = C_c x_c + D_c e
    x_o+ = Phi_o x_o + Gamma_o [i; y]     (LQG only)
    x_c+ = Phi_c x_c + Gamma_c e,          x+ = Phi x + Gamma i

with the gains of the tables interpolated at S. `numpy_loop` steps it sample by sample in Python
(numpy products), `closed_matrices` gives the one closed-loop matrix that `scipy.signal.dlsim`
steps. The rotor starts offset by `offset_m` in x at both sensors' rigid translation (a free
response; the cost per step does not depend on the forcing).
"""
import json
import os
import subprocess

import numpy as np


def _json(cmd):
    return json.loads(subprocess.run(cmd, check=True, capture_output=True, text=True).stdout)


def _at(table, speeds, s, shape):
    """Linear interpolation of a gain table in speed, held outside (as the controller does)."""
    j = max([k for k in range(len(speeds)) if speeds[k] <= s] or [0])
    j1 = min(j + 1, len(speeds) - 1)
    w = 0.0 if j1 == j else min(max((s - speeds[j]) / (speeds[j1] - speeds[j]), 0.0), 1.0)
    return ((1 - w) * np.array(table[j]) + w * np.array(table[j1])).reshape(shape)


def build(binary, rotor, speed_hz, controller, tmp):
    """The plant and controller matrices of the loop (a dict of numpy arrays)."""
    from scipy.signal import cont2discrete

    ss = _json([binary, "statespace", rotor, "--amb", "--analytic", "--speed", str(speed_hz), "--json"])
    out = os.path.join(tmp, f"export-{controller}")
    subprocess.run([binary, "--quiet", "export-controller", rotor, "--controller", controller, "--out", out],
                   check=True, capture_output=True)
    c = json.load(open(os.path.join(out, controller, "controller.json")))
    a, b, cm = (np.array(ss[k], dtype=float) for k in ("a", "b", "c"))
    na, nc, t = c["n_axes"], c["n_controller"], 1.0 / c["sample_rate_hz"]
    # Axis k: current input k (i_<amb>_<x|y>), sensor output k, in the file's order.
    cur = [j for j, name in enumerate(ss["inputs"]) if name.startswith("i_")]
    if len(cur) != na or cm.shape[0] != na:
        raise SystemExit(f"{len(cur)} currents and {cm.shape[0]} sensors for {na} axes")
    n = a.shape[0]
    phi, gam, *_ = cont2discrete((a, b[:, cur], np.eye(n), np.zeros((n, na))), t, method="zoh")
    sens = list(range(na))
    m = {"phi": phi, "gam": gam, "cy": cm[sens, :], "na": na, "nc": nc, "n": n, "kind": c["kind"],
         "phi_c": np.array(c["phi_c"]).reshape(nc, nc), "gam_c": np.array(c["gamma_c"]).reshape(nc, na),
         "c_c": np.array(c["c_c"]).reshape(na, nc), "d_c": np.array(c["d_c"]).reshape(na, na)}
    if c["kind"] != "pid":
        npl = c["n_plant"]
        k = _at(c["k"], c["speeds_hz"], speed_hz, (na, nc + npl))
        m["k_c"], m["k_p"] = k[:, :nc], k[:, nc:]
    if c["kind"] == "lqg":
        m["phi_o"] = _at(c["phi_o"], c["speeds_hz"], speed_hz, (npl, npl))
        m["gam_o"] = _at(c["gamma_o"], c["speeds_hz"], speed_hz, (npl, 2 * na))
    return m


def initial(m, offset_m):
    """The offset initial state (x, x_c, x_o): a rigid translation seen by the sensors."""
    x = np.linalg.lstsq(m["cy"], np.full(m["na"], offset_m) * np.array([1, 0] * (m["na"] // 2)), rcond=None)[0]
    return x, np.zeros(m["nc"]), np.zeros(m["phi_o"].shape[0]) if "phi_o" in m else None


def numpy_loop(m, steps, offset_m=1e-5):
    """Steps the loop sample by sample; returns the sensor history (steps × axes)."""
    x, xc, xo = initial(m, offset_m)
    ys = np.empty((steps, m["na"]))
    kind = m["kind"]
    for k in range(steps):
        y = m["cy"] @ x
        ys[k] = y
        e = -y
        if kind == "lq":
            e = e - m["k_c"] @ xc - m["k_p"] @ x
        elif kind == "lqg":
            e = e - m["k_c"] @ xc - m["k_p"] @ xo
        i = m["c_c"] @ xc + m["d_c"] @ e
        if kind == "lqg":
            xo = m["phi_o"] @ xo + m["gam_o"] @ np.concatenate([i, y])
        xc = m["phi_c"] @ xc + m["gam_c"] @ e
        x = m["phi"] @ x + m["gam"] @ i
    return ys


def closed_matrices(m):
    """(A_cl, C_cl, x0) of the same loop in one state (x, x_c[, x_o]) for `dlsim`."""
    phi, gam, cy, d_c, c_c = m["phi"], m["gam"], m["cy"], m["d_c"], m["c_c"]
    phi_c, gam_c = m["phi_c"], m["gam_c"]
    n, nc = m["n"], m["nc"]
    kp = m.get("k_p", np.zeros((m["na"], n)))
    kc = m.get("k_c", np.zeros((m["na"], nc)))
    if m["kind"] != "lqg":
        ey = cy + kp  # e = -(ey x + kc x_c)
        acl = np.block([[phi - gam @ d_c @ ey, gam @ (c_c - d_c @ kc)],
                        [-gam_c @ ey, phi_c - gam_c @ kc]])
        ccl = np.hstack([cy, np.zeros((m["na"], nc))])
    else:
        no = m["phi_o"].shape[0]
        go_i, go_y = m["gam_o"][:, :m["na"]], m["gam_o"][:, m["na"]:]
        # e = -(cy x + kc x_c + kp x_o); i = c_c x_c + d_c e.
        e_x, e_c, e_o = -cy, -kc, -kp
        i_x, i_c, i_o = d_c @ e_x, c_c + d_c @ e_c, d_c @ e_o
        acl = np.block([[phi + gam @ i_x, gam @ i_c, gam @ i_o],
                        [gam_c @ e_x, phi_c + gam_c @ e_c, gam_c @ e_o],
                        [go_i @ i_x + go_y @ cy, go_i @ i_c, m["phi_o"] + go_i @ i_o]])
        ccl = np.hstack([cy, np.zeros((m["na"], nc + no))])
    return acl, ccl


def dlsim_loop(m, steps, offset_m=1e-5):
    """The same loop by `scipy.signal.dlsim`; returns the sensor history (steps × axes)."""
    from scipy.signal import dlsim

    acl, ccl = closed_matrices(m)
    x, xc, xo = initial(m, offset_m)
    x0 = np.concatenate([x, xc] + ([xo] if xo is not None else []))
    t = 1.0
    sys = (acl, np.zeros((acl.shape[0], 1)), ccl, np.zeros((ccl.shape[0], 1)), t)
    _, y, _ = dlsim(sys, np.zeros((steps, 1)), x0=x0)
    return y
