"""The DSP's discrete LQ problem of an example rebuilt at a sample rate (as lqg_rates.py builds
it: the law by Tustin, the plant part by ZOH, F = [Phi_c, -Gam_c C_p; Gam_p C_d, Phi_p -
Gam_p D_d C_p], G = [Gam_c; Gam_p D_d], Q T, R T), and the accuracy of two solutions of its DARE
X = F^T X F - F^T X G (R + G^T X G)^-1 G^T X F + Q: ambrotor's (dumped by
tests/suite/lqg_rates.rs `dump_the_dsp_problems`, with its gain K) and scipy's
solve_discrete_are, each refined by Newton's method (Hewer: X <- the solution of the Stein
equation of its closed loop, solved exactly by a Kronecker solve) to tell how far each is from
the exact solution (an indication only where the Stein operator is far from singular: with
||L^-1|| up to 1e15 here the refinement itself carries errors of 1e-9).

Printed per dump: the relative residual ||F^T X F - X - F^T X G K + Q|| / ||X|| of each X (K its
own gain), the relative distance of each X and K to the refined solution, the closed loop's
spectral radius, the conditioning of the problem (the Stein operator L(Y) = Y - A_c^T Y A_c of
the closed loop A_c = F - G K: ||L^-1|| from the smallest singular value of I - A_c^T (x) A_c^T,
which bounds the error of X by ||L^-1|| times the residual), and the scales of Q, R and of
G^T X G (R is small beside it: the gain is set by X, not by R).

With `--gains`: scipy's gains on the problem of the file's rate sampled at 20 and 40 kHz
(`gains` below).

Run:  cargo test --release --test suite lqg_rates::dump_the_dsp_problems -- --ignored
      python3 rates_dare_residuals.py [seed_rotor_x2 ...]
      python3 rates_dare_residuals.py --gains > GAINS.json
"""

import json
import sys
from pathlib import Path

import numpy as np
import scipy.linalg as sl
import scipy.signal as ss

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[2]
DUMPS = ROOT / "target" / "lqg_rates"
sys.path.insert(0, str(HERE))


def tustin(A, B, C, D, T):
    """The bilinear map of (A, B, C, D): scipy's, the realisation of
    asbuilt_sampled_loop.tustin (Phi = M (I + A T/2), Gam = M B T, C M, D + C M B T/2,
    M = (I - A T/2)^-1)."""
    pc, gc, cd, dd, _ = ss.cont2discrete((A, B, C, D), T, method="bilinear")
    return pc, gc, cd, dd


def problem(p):
    m = {k: np.array(p[k], dtype=float) for k in
         ["a_c", "b_c", "c_c", "d_c", "a_p", "b_i", "c_p", "q", "r"]}
    T = 1.0 / p["sample_rate_hz"]
    pc, gc, cd, dd = tustin(m["a_c"], m["b_c"], m["c_c"], m["d_c"], T)
    ap, bi, cp = m["a_p"], m["b_i"], m["c_p"]
    n_p, na = ap.shape[0], bi.shape[1]
    e = sl.expm(np.block([[ap, bi], [np.zeros((na, n_p + na))]]) * T)
    phi, gam = e[:n_p, :n_p], e[:n_p, n_p:]
    f = np.block([[pc, -gc @ cp], [gam @ cd, phi - gam @ dd @ cp]])
    g = np.vstack([gc, gam @ dd])
    return f, g, m["q"] * T, m["r"] * T


def gain(f, g, r, x):
    return np.linalg.solve(r + g.T @ x @ g, g.T @ x @ f)


def residual(f, g, q, r, x):
    k = gain(f, g, r, x)
    res = f.T @ x @ f - x - f.T @ x @ g @ k + q
    return float(np.linalg.norm(res) / np.linalg.norm(x))


def stein(ac, w):
    """X = A_c^T X A_c + W by the Kronecker solve (exact to round-off, no iteration)."""
    n = ac.shape[0]
    big = np.eye(n * n) - np.kron(ac.T, ac.T)
    x = np.linalg.solve(big, w.reshape(-1, order="F")).reshape((n, n), order="F")
    return 0.5 * (x + x.T)


def hewer(f, g, q, r, x, steps=4):
    for _ in range(steps):
        k = gain(f, g, r, x)
        ac = f - g @ k
        x = stein(ac, q + k.T @ r @ k)
    return x


def one(name):
    p = json.loads((DUMPS / f"{name}.json").read_text())
    f, g, q, r = problem(p)
    x_ours = np.array(p["x"], dtype=float)
    x_scipy = sl.solve_discrete_are(f, g, q, r)
    x_ref = hewer(f, g, q, r, x_scipy)
    k_ref = gain(f, g, r, x_ref)
    ac = f - g @ k_ref
    n = ac.shape[0]
    smin = np.linalg.svd(np.eye(n * n) - np.kron(ac.T, ac.T), compute_uv=False)[-1]
    rel = lambda a, b: float(np.linalg.norm(a - b) / np.linalg.norm(b))  # noqa: E731
    out = {"dump": name, "sample_rate_hz": p["sample_rate_hz"], "n": n,
           "ambrotor_reported_residual": p.get("dare_residual"),
           "ambrotor_steps": p.get("dare_steps"),
           "spectral_radius": float(max(abs(np.linalg.eigvals(ac)))),
           "stein_inverse_norm": float(1.0 / smin),
           "norm_q": float(np.linalg.norm(q)), "norm_r": float(np.linalg.norm(r)),
           "norm_gtxg": float(np.linalg.norm(g.T @ x_ref @ g)),
           "residual_refined": residual(f, g, q, r, x_ref)}
    for who, x in [("ambrotor", x_ours), ("scipy", x_scipy)]:
        out[who] = {"residual": residual(f, g, q, r, x),
                    "x_rel_to_refined": rel(x, x_ref),
                    "k_rel_to_refined": rel(gain(f, g, r, x), k_ref),
                    "k_p_rel_to_refined": rel(gain(f, g, r, x)[:, -p["a_p"].__len__():],
                                              k_ref[:, -p["a_p"].__len__():])}
    k_dumped = np.array(p["k"], dtype=float)
    out["ambrotor_k_dumped_rel_to_refined"] = rel(k_dumped, k_ref)
    out["ambrotor_k_dumped_rel_to_scipy"] = rel(k_dumped, gain(f, g, r, x_scipy))
    return out


def gains():
    """Reference gains: per example and rate (the file's 20 kHz and twice it), the DSP's discrete LQ gain K at 400 Hz of the continuous problem dumped at
    the file's rate (`NAME_x1.json`: the design's PID gains, weight and plant, all independent
    of the rate), solved by scipy, with its DARE residual. Not refined: on the UFU rig's
    problems the Stein operator's inverse has a norm of 1e15, and the Kronecker solve of the
    refinement moves K by 2e-9 away from both solvers, which agree to 1e-10."""
    out = {}
    for name in ["seed_rotor", "ufu_amb_rig"]:
        p = json.loads((DUMPS / f"{name}_x1.json").read_text())
        out[name] = []
        for rate in [20000.0, 40000.0]:
            f, g, q, r = problem(dict(p, sample_rate_hz=rate))
            x = sl.solve_discrete_are(f, g, q, r)
            out[name].append({"sample_rate_hz": rate, "speed_hz": p["speed_hz"],
                              "residual": residual(f, g, q, r, x),
                              "k": gain(f, g, r, x).tolist()})
    return out


if __name__ == "__main__":
    if sys.argv[1:] == ["--gains"]:
        print(json.dumps(gains(), indent=1))
        sys.exit(0)
    names = sys.argv[1:] or ["seed_rotor_x1", "seed_rotor_x2", "ufu_amb_rig_x1", "ufu_amb_rig_x2"]
    print(json.dumps([one(nm) for nm in names], indent=1))
