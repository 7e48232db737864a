#!/usr/bin/env python3
"""scipy peer, case `care`: scipy.linalg.solve_continuous_are(A, B, Q, R)."""
import time

from common import base_parser, drive, protect_stdout


def main():
    p = base_parser(__doc__)
    a = p.parse_args()
    out = protect_stdout()
    t0 = time.perf_counter()
    import importlib.metadata as md
    import platform
    import scipy
    import scipy.linalg as sla
    import care_common as cc
    t_import = time.perf_counter() - t0
    A, B, Q, R = cc.load(a.model)
    header = {"case": "care", "program": "scipy", "version": scipy.__version__,
              "versions": {"python": platform.python_version(), "scipy": scipy.__version__,
                           "numpy": md.version("numpy")},
              "method": "scipy.linalg.solve_continuous_are (balanced, ordered QZ/Schur of the Hamiltonian pencil)"}
    drive(out, a, header, lambda: sla.solve_continuous_are(A, B, Q, R),
          lambda X: cc.result(A, B, Q, R, X), {"import_s": t_import})


if __name__ == "__main__":
    main()
