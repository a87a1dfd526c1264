#!/usr/bin/env python3
"""SciPy's shift-invert Lanczos on the membrane of `cargo bench --bench modal`
(`modal/membrane_20k`), for the comparison with quell's eigsh_shift_invert.

The bilinear membrane on the unit square, clamped on its boundary, with
SIDE x SIDE interior nodes (h = 1/(SIDE+1)): with the 1-D linear-element
matrices K1 = tridiag(-1, 2, -1)/h and M1 = h/6 tridiag(1, 4, 1),

    K = K1 (x) M1 + M1 (x) K1,    M = M1 (x) M1        (x = Kronecker product)

so that lambda_ij = lambda_i + lambda_j exactly, with
lambda_j = (6/h^2)(1 - cos(j pi h))/(2 + cos(j pi h)).

Times scipy.sparse.linalg.eigsh(K, k=20, M=M, sigma=0) (ARPACK mode 3 on
SuperLU of K - sigma M; the factorisation is inside the call, as it is in
quell's), once untimed then --reps times; checks the eigenvalues against the
analytical ones; prints one JSON object (median, min, max error) on stdout.

    target/reference-venv/bin/python scripts/bench/eigsh.py [--side 142] [--reps 7]
"""

from __future__ import annotations

import argparse
import json
import platform
import statistics
import time

import numpy as np
import scipy
import scipy.sparse as sp
from scipy.sparse.linalg import eigsh


def bar(n: int) -> tuple[sp.csc_matrix, sp.csc_matrix]:
    h = 1.0 / (n + 1)
    e = np.ones(n - 1)
    k1 = sp.diags([-e, 2 * np.ones(n), -e], [-1, 0, 1]) / h
    m1 = sp.diags([e, 4 * np.ones(n), e], [-1, 0, 1]) * (h / 6)
    return sp.csc_matrix(k1), sp.csc_matrix(m1)


def analytical(n: int, count: int) -> np.ndarray:
    h = 1.0 / (n + 1)
    j = np.arange(1, count + 1)
    c = np.cos(j * np.pi * h)
    lam = 6 / h**2 * (1 - c) / (2 + c)
    return np.sort((lam[:, None] + lam[None, :]).ravel())[:count]


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--side", type=int, default=142)
    ap.add_argument("--modes", type=int, default=20)
    ap.add_argument("--reps", type=int, default=7)
    args = ap.parse_args()
    k1, m1 = bar(args.side)
    k = sp.csc_matrix(sp.kron(k1, m1) + sp.kron(m1, k1))
    m = sp.csc_matrix(sp.kron(m1, m1))
    want = analytical(args.side, args.modes)

    def run() -> np.ndarray:
        vals = eigsh(k, k=args.modes, M=m, sigma=0, which="LM")[0]
        return np.sort(vals)

    vals = run()
    rel_err = float(np.max(np.abs(vals - want) / want))
    if rel_err > 1e-8:
        raise SystemExit(f"SciPy eigenvalues off the analytical ones by {rel_err:e}")
    times = []
    for _ in range(args.reps):
        t0 = time.perf_counter()
        run()
        times.append(time.perf_counter() - t0)
    print(
        json.dumps(
            {
                "dofs": k.shape[0],
                "modes": args.modes,
                "median_ms": 1e3 * statistics.median(times),
                "min_ms": 1e3 * min(times),
                "reps": args.reps,
                "max_rel_error_vs_analytical": rel_err,
                "scipy": scipy.__version__,
                "numpy": np.__version__,
                "python": platform.python_version(),
            }
        )
    )


if __name__ == "__main__":
    main()
