#!/usr/bin/env python3
"""python-control peer, case `care`: control.lqr(A, B, Q, R); its S is the CARE solution X."""
import time

from common import base_parser, drive, protect_stdout


def main():
    p = base_parser(__doc__)
    a = p.parse_args()
    out = protect_stdout()
    t0 = time.perf_counter()
    import importlib.metadata as md
    import platform
    import control
    import care_common as cc
    t_import = time.perf_counter() - t0
    A, B, Q, R = cc.load(a.model)
    try:
        import slycot  # noqa: F401
        backend = "slycot"
    except ImportError:
        backend = "scipy"
    header = {"case": "care", "program": "python-control", "version": control.__version__,
              "versions": {"python": platform.python_version(), "control": control.__version__,
                           "scipy": md.version("scipy"), "numpy": md.version("numpy")},
              "method": f"control.lqr (backend: {backend})"}
    drive(out, a, header, lambda: control.lqr(A, B, Q, R)[1],
          lambda X: cc.result(A, B, Q, R, X), {"import_s": t_import})


if __name__ == "__main__":
    main()
