#!/usr/bin/env python3
"""ROSS peer, case `frf`: |x_out / F_in| (m/N) at F excitation frequencies and a fixed rotor speed.

Force in x at the node at --input-z, displacement in x at the node at --output-z. Timed call:
Rotor.run_freq_response(speed_range=omega, speed=Omega), which (ROSS 3.1.0) assembles the
matrices and inverts the full dynamic stiffness matrix at every frequency (all inputs and
outputs), so it does more work than a one-input one-output response needs; say so with its ratio."""
import math
import sys
import time

from common import ModelError, base_parser, drive, linspace, load_rotor, node_at, protect_stdout


def main():
    p = base_parser(__doc__)
    p.add_argument("--speed-hz", type=float, required=True)
    p.add_argument("--freq-min-hz", type=float, required=True)
    p.add_argument("--freq-max-hz", type=float, required=True)
    p.add_argument("--n-freq", type=int, default=1000)
    p.add_argument("--input-z", type=float, required=True)
    p.add_argument("--output-z", type=float, required=True)
    p.add_argument("--soft-k", type=float, default=None)
    out = protect_stdout()
    import numpy as np
    import ross_model as rm
    a = p.parse_args()
    t0 = time.perf_counter()
    rs = rm.import_ross()
    t_import = time.perf_counter() - t0
    model = load_rotor(a.model)
    rotor = rm.build(rs, model, a.soft_k)
    n_in, n_out = node_at(model, a.input_z), node_at(model, a.output_z)
    dof_in, dof_out = rotor.number_dof * n_in + 0, rotor.number_dof * n_out + 0
    freqs_hz = linspace(a.freq_min_hz, a.freq_max_hz, a.n_freq)
    omega = np.array(freqs_hz) * 2 * math.pi
    speed = 2 * math.pi * a.speed_hz

    def run_once():
        rm.clear_cache(getattr(rotor, "_run_freq_response", None))
        return rotor.run_freq_response(speed_range=omega, speed=speed)

    def result(resp):
        h = resp.freq_resp[dof_out, dof_in, :]
        return {"speed_hz": a.speed_hz, "frequencies_hz": freqs_hz, "magnitude": np.abs(h).tolist(),
                "input_node": n_in, "output_node": n_out, "n_dof": rotor.ndof}

    v = rm.versions()
    header = {"case": "frf", "program": "ross", "version": v["ross-rotordynamics"], "versions": v,
              "method": "Rotor.run_freq_response(speed_range, speed): LU of the full dynamic stiffness "
                        "and its full inverse at every frequency"}
    drive(out, a, header, run_once, result, {"import_s": t_import})


if __name__ == "__main__":
    try:
        main()
    except ModelError as e:
        print(f"error: {e}", file=sys.stderr)
        sys.exit(2)
