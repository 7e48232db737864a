"""Independent full-FE sampled loop of an example with the DSP's exported controllers (reference
values for the report of the controllers as built): the plant is the numpy FE rotor with its chain
of asbuilt_sampled_loop.py (amplifier and sensor lags held over one sample, the delay as whole
samples); the controllers are the difference equations `ambrotor export-controller` writes
(controller.json of each of pid/, lqg/), stepped as the C code steps them:

    e    = -(y + K [x_c; x_o])            (K = 0 for PID alone)
    i    = C_c x_c + D_c e
    x_o' = Phi_o x_o + Gamma_o [i; y]      (PID + LQG's Kalman predictor)
    x_c' = Phi_c x_c + Gamma_c e

at the export's grid speeds (no interpolation). The loop's one-sample matrix is assembled here
from those tables and the FE plant; its spectral radius and its least damped pole (s = ln z / T,
frequency and damping ratio) are printed per controller and speed. Only the exported numbers come
from ambrotor.

Run:  ambrotor export-controller examples/ufu_amb_rig.toml --out /tmp/exp
      python3 asbuilt_dsp_loop.py ufu_amb_rig /tmp/exp [speed index ...]
The fixture of tests/suite/export_design.rs: the compressor with `[runup] end_hz = 400.0`
appended (the gain table every 20 Hz to 400 Hz, the design's speeds),
      ambrotor export-controller compressor400.toml --out /tmp/exp400
      python3 asbuilt_dsp_loop.py compressor /tmp/exp400 0 10 20 \
          > ../../fixtures/export_design_compressor.json
"""

import json
import sys
from pathlib import Path

import numpy as np

ARGS = list(sys.argv)
NAME, EXPORT = ARGS[1], Path(ARGS[2])
sys.argv = [ARGS[0], NAME]
sys.path.insert(0, str(Path(__file__).resolve().parent))
import asbuilt_sampled_loop as fe  # noqa: E402  (the FE plant of the same example)


def table(c, key, j, rows, cols):
    return np.array(c[key][j] if isinstance(c[key][0], list) else c[key]).reshape(rows, cols)


def dsp(c, j):
    """The exported controller at grid point j as (A, B, C, D) from y to i (its axis order)."""
    na, nc, no = c["n_axes"], c["n_controller"], c["n_plant"]
    pc = np.array(c["phi_c"]).reshape(nc, nc)
    gc = np.array(c["gamma_c"]).reshape(nc, na)
    cc = np.array(c["c_c"]).reshape(na, nc)
    dc = np.array(c["d_c"]).reshape(na, na)
    if c["kind"] == "pid":
        return pc, -gc, cc, -dc
    assert c["kind"] == "lqg", "PID + LQ feeds back the design model's states: not on the FE rotor"
    k = table(c, "k", j, na, nc + no)
    kc, ko = k[:, :nc], k[:, nc:]
    po = table(c, "phi_o", j, no, no)
    go = table(c, "gamma_o", j, no, 2 * na)
    gi, gy = go[:, :na], go[:, na:]
    # e = -y - Kc xc - Ko xo;  i = (Cc - Dc Kc) xc - Dc Ko xo - Dc y.
    ci = np.hstack([cc - dc @ kc, -dc @ ko])
    di = -dc
    a = np.block([[pc - gc @ kc, -gc @ ko], [gi @ (cc - dc @ kc), po - gi @ dc @ ko]])
    b = np.vstack([-gc, gy - gi @ dc])
    return a, b, ci, di


def axis_map(c, axes):
    """Index of each exported axis (e.g. B2_x) in the FE plant's axes ((AMB, plane), x first)."""
    names = [f'{fe.ambs[a]["name"]}_{"xy"[p]}' for a, p in axes]
    return [names.index(n) for n in c["axes"]]


def loop(c, j, speed_hz):
    phi, gam, cp, a_cont, axes = fe.sampled_plant(speed_hz)
    pm = axis_map(c, axes)
    gam, cp = gam[:, pm], cp[pm, :]  # the plant in the controller's axis order
    ak, bk, ck, dk = dsp(c, j)
    top = np.hstack([phi + gam @ dk @ cp, gam @ ck])
    bot = np.hstack([bk @ cp, ak])
    return np.vstack([top, bot]), np.linalg.eigvals(a_cont)


def summary(z, t, plant_poles):
    lam = np.log(z.astype(complex)) / t
    ok = [k for k in range(len(z)) if not fe.aliased(lam[k], plant_poles)]
    k = max(ok, key=lambda k: abs(z[k]))
    l = lam[k]
    # The least damped oscillating pole below the Nyquist frequency (the whole-rotor verdict's
    # "least damped" pole), beside the pole of the largest |z|.
    osc = [k for k in ok if abs(lam[k].imag) > 1e-6 * abs(lam[k])]
    m = min(osc, key=lambda k: -lam[k].real / abs(lam[k]))
    return {"radius": float(abs(z[k])), "frequency_hz": float(abs(l.imag) / (2 * np.pi)),
            "damping_ratio": float(-l.real / abs(l)) if abs(l) > 0 else 0.0,
            "radius_all": float(np.max(np.abs(z))),
            "least_damped": {"frequency_hz": float(abs(lam[m].imag) / (2 * np.pi)),
                             "damping_ratio": float(-lam[m].real / abs(lam[m])),
                             "radius": float(abs(z[m]))}}


def main(picks):
    out = {"rotor": f"examples/{NAME}.toml", "fe_nodes": fe.nn, "controllers": {}}
    grid = json.loads((EXPORT / "lqg" / "controller.json").read_text())["speeds_hz"]
    picks = picks or [0, len(grid) // 2, len(grid) - 1]
    for kind in ["pid", "lqg"]:
        c = json.loads((EXPORT / kind / "controller.json").read_text())
        t = 1.0 / c["sample_rate_hz"]
        assert abs(t - fe.T) < 1e-15 * t
        rows = []
        for j in picks:
            m, plant_poles = loop(c, j, grid[j])
            rows.append({"speed_hz": grid[j], **summary(np.linalg.eigvals(m), t, plant_poles)})
        out["controllers"][kind] = {"n_estimator": c["n_plant"], "per_speed": rows}
    print(json.dumps(out, indent=1))


if __name__ == "__main__":
    main([int(a) for a in ARGS[3:]])
