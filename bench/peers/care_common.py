"""CARE/LQR problem files: JSON {"A": [[...]], "B": [[...]], "Q": [[...]], "R": [[...]]}, row-major."""
import json

import numpy as np


def load(path):
    with open(path) as f:
        d = json.load(f)
    return tuple(np.array(d[k], dtype=float) for k in ("A", "B", "Q", "R"))


def residual(A, B, Q, R, X):
    """Relative residual of A'X + XA - XBR^-1B'X + Q = 0 (Frobenius norms):
    ||res|| / (||A'X|| + ||XA|| + ||XBR^-1B'X|| + ||Q||)."""
    XB = X @ B
    G = XB @ np.linalg.solve(R, XB.T)
    AX = A.T @ X
    res = AX + X @ A - G + Q
    fro = lambda M: float(np.linalg.norm(M, "fro"))
    return fro(res) / (fro(AX) + fro(X @ A) + fro(G) + fro(Q))


def result(A, B, Q, R, X):
    X = np.asarray(X)
    ev = np.linalg.eigvals(A - B @ np.linalg.solve(R, B.T @ X))
    return {"residual": residual(A, B, Q, R, X), "x_fro_norm": float(np.linalg.norm(X, "fro")),
            "n_states": int(A.shape[0]), "n_inputs": int(B.shape[1]),
            "closed_loop_max_real": float(ev.real.max()),
            "x_symmetry_err": float(np.linalg.norm(X - X.T, "fro") / np.linalg.norm(X, "fro"))}
