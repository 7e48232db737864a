#!/usr/bin/env python3
"""ROSS peer, case `modal`: the K lowest lateral damped natural frequencies at one speed."""
import math
import sys
import time

from common import ModelError, base_parser, drive, load_rotor, protect_stdout


def rel_err(f, ref):
    if ref is None:
        return None
    return max(abs(x - y) / abs(y) for x, y in zip(f, ref))


def main():
    p = base_parser(__doc__)
    p.add_argument("--speed-hz", type=float, default=0.0)
    out = protect_stdout()
    import ross_model as rm
    rm.add_ross_args(p)
    a = p.parse_args()
    t0 = time.perf_counter()
    rs = rm.import_ross()
    t_import = time.perf_counter() - t0
    model = load_rotor(a.model)
    rotor = rm.build(rs, model, a.soft_k)
    method = rm.pick_method(a.method, model)
    speed = 2 * math.pi * a.speed_hz
    num_modes = 2 * (a.modes + 2 + a.extra)  # the rule run_campbell uses for its run_modal calls

    def run_once():
        rm.clear_cache(rotor.run_modal)
        return rm.run_modal(rotor, speed, num_modes, method)

    ref = {}

    def reference():
        rm.clear_cache(rotor.run_modal)
        ref["dense"] = rm.dense_lateral_hz(rotor, speed, a.modes, a.min_freq_hz)

    def result(modal):
        f = rm.lateral_frequencies_hz(modal.evalues, modal.evectors, rotor.ndof, a.modes, a.min_freq_hz,
                                    rotor.number_dof)
        return {"speed_hz": a.speed_hz, "frequencies_hz": f, "n_dof": rotor.ndof,
                "dense_reference_max_rel_err": rel_err(f, ref.get("dense")),
                "ross_arpack_fallbacks": int(method == "arpack" and len(modal.evalues) > 2 * num_modes)}

    v = rm.versions()
    header = {"case": "modal", "program": "ross", "version": v["ross-rotordynamics"], "versions": v,
              "method": "Rotor.run_modal, " + rm.METHOD_TEXT[method]}
    drive(out, a, header, run_once, result, {"import_s": t_import}, reference)


if __name__ == "__main__":
    try:
        main()
    except ModelError as e:
        print(f"error: {e}", file=sys.stderr)
        sys.exit(2)
