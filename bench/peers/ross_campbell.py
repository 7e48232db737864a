#!/usr/bin/env python3
"""ROSS peer, case `campbell`: K lowest lateral damped natural frequencies at S speeds.

method arpack: Rotor.run_campbell (ROSS's own Campbell: run_modal with ARPACK per speed + MAC
tracking). method dense (auto-chosen for rotors without bearings, where ROSS's ARPACK call does
not converge): a loop of Rotor.run_modal(speed, sparse=False)."""
import math
import sys
import time

from common import ModelError, base_parser, drive, linspace, load_rotor, protect_stdout


def main():
    p = base_parser(__doc__)
    p.add_argument("--speed-max-hz", type=float, required=True)
    p.add_argument("--speed-min-hz", type=float, default=0.0)
    p.add_argument("--n-speeds", type=int, default=101)
    p.add_argument("--dense-ref-speeds", type=int, default=3,
                   help="speeds (first, last, evenly between) checked against a full dense eig; 0 = none")
    out = protect_stdout()
    import numpy as np
    import ross_model as rm
    rm.add_ross_args(p)
    a = p.parse_args()
    t0 = time.perf_counter()
    rs = rm.import_ross()
    t_import = time.perf_counter() - t0
    model = load_rotor(a.model)
    rotor = rm.build(rs, model, a.soft_k)
    method = rm.pick_method(a.method, model)
    speeds_hz = linspace(a.speed_min_hz, a.speed_max_hz, a.n_speeds)
    speeds = np.array(speeds_hz) * 2 * math.pi
    kp = a.modes + a.extra

    def run_once():
        rm.clear_cache(rotor.run_modal)
        if method == "dense":
            return [rotor.run_modal(speed=w, num_modes=2 * kp, sparse=False) for w in speeds]
        camp = rotor.run_campbell(speeds, frequencies=kp)
        return [camp.modal_results[w] for w in speeds]

    def freqs(modals):
        return [rm.lateral_frequencies_hz(m.evalues, m.evectors, rotor.ndof, a.modes, a.min_freq_hz,
                                    rotor.number_dof)
                for m in modals]

    ref = {}

    def reference():
        n = min(a.dense_ref_speeds, len(speeds))
        if n <= 0:
            return
        idx = sorted({round(i * (len(speeds) - 1) / max(n - 1, 1)) for i in range(n)})
        rm.clear_cache(rotor.run_modal)
        ref["idx"] = idx
        ref["f"] = [rm.dense_lateral_hz(rotor, speeds[i], a.modes, a.min_freq_hz) for i in idx]

    def result(modals):
        f = freqs(modals)
        res = {"speeds_hz": speeds_hz, "frequencies_hz": f, "n_dof": rotor.ndof,
               # ROSS falls back to scipy.linalg.eig when ARPACK fails: all 2*ndof eigenvalues come back
               "ross_arpack_fallbacks": sum(1 for m in modals if len(m.evalues) > 4 * (kp + 2))
               if method == "arpack" else 0}
        if ref.get("idx"):
            res["dense_reference_max_rel_err"] = max(
                abs(x - y) / abs(y) for i, fr in zip(ref["idx"], ref["f"]) for x, y in zip(f[i], fr))
            res["dense_reference_speeds_hz"] = [speeds_hz[i] for i in ref["idx"]]
        return res

    v = rm.versions()
    what = ("Rotor.run_campbell" if method == "arpack" else "loop of Rotor.run_modal(sparse=False)")
    header = {"case": "campbell", "program": "ross", "version": v["ross-rotordynamics"], "versions": v,
              "method": f"{what}, {rm.METHOD_TEXT[method]}, frequencies={kp}"}
    drive(out, a, header, run_once, result, {"import_s": t_import}, reference)


if __name__ == "__main__":
    try:
        main()
    except ModelError as e:
        print(f"error: {e}", file=sys.stderr)
        sys.exit(2)
