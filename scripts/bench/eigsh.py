#!/usr/bin/env python3
"""SciPy's shift-invert Lanczos on the matrices of `cargo bench --bench modal`,
for the comparison with quell's eigsh_shift_invert: the membrane
(`modal/membrane_20k`, built here), or with --mtx DIR a plate
(`modal/plate_60x60`, `modal/plate_250x250`) whose K.mtx and M.mtx the bench
wrote with quell's Matrix Market writer (QUELL_BENCH_EXPORT=DIR).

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

    target/ref-venv/bin/python scripts/bench/eigsh.py [--side 142] [--reps 7]

With --mtx DIR: reads DIR/K.mtx, DIR/M.mtx (scipy.io.mmread) and quell's
DIR/quell.json (eigenvalues and residuals from the bench), times eigsh
likewise, and reports the largest relative difference of the eigenvalues
from quell's and SciPy's own residuals |K x - lambda M x| / (|K|_1 + lambda
|M|_1) |x|. Peak memory: run under /usr/bin/time -v (--reps 1 for a single
solve). SciPy's eigenvalues and residuals are also written to DIR/scipy.json
before the comparison, so that `--compare DIR` can check a later quell.json
against them without another ten-minute eigsh (the 250 000-DOF plate).
"""

from __future__ import annotations

import argparse
import json
import platform
import statistics
import time

import pathlib

import numpy as np
import scipy
import scipy.io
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
    ap.add_argument("--mtx", type=pathlib.Path, help="a folder with K.mtx, M.mtx, quell.json")
    ap.add_argument(
        "--compare", type=pathlib.Path, help="a folder with scipy.json and quell.json: no eigsh"
    )
    args = ap.parse_args()
    if args.compare is not None:
        ref = json.loads((args.compare / "scipy.json").read_text())
        quell = json.loads((args.compare / "quell.json").read_text())
        s_vals = np.array(ref["eigenvalues"][: args.modes])
        q_vals = np.array(quell["eigenvalues"][: args.modes])
        print(
            json.dumps(
                {
                    "dofs": quell["dofs"],
                    "max_rel_diff_vs_quell": float(np.max(np.abs(s_vals - q_vals) / s_vals)),
                    "scipy_worst_residual": ref["scipy_worst_residual"],
                    "quell_worst_residual": max(quell["residuals"]),
                    "scipy_seconds": ref["seconds"],
                    "quell_seconds_untimed_run": quell["seconds"],
                }
            )
        )
        return
    quell = None
    if args.mtx is None:
        k1, m1 = bar(args.side)
        k = sp.csc_matrix(sp.kron(k1, m1) + sp.kron(m1, k1))
        m = sp.csc_matrix(sp.kron(m1, m1))
        want = analytical(args.side, args.modes)
    else:
        k = sp.csc_matrix(scipy.io.mmread(args.mtx / "K.mtx"))
        m = sp.csc_matrix(scipy.io.mmread(args.mtx / "M.mtx"))
        qpath = args.mtx / "quell.json"
        quell = json.loads(qpath.read_text()) if qpath.exists() else None
        want = np.array(quell["eigenvalues"][: args.modes]) if quell else None

    def run() -> tuple[np.ndarray, np.ndarray]:
        vals, vecs = eigsh(k, k=args.modes, M=m, sigma=0, which="LM")
        order = np.argsort(vals)
        return vals[order], vecs[:, order]

    t0 = time.perf_counter()
    vals, vecs = run()
    first = time.perf_counter() - t0
    norm1 = lambda a: float(abs(a).sum(axis=0).max())  # noqa: E731
    res = np.linalg.norm(k @ vecs - (m @ vecs) * vals, axis=0) / (
        (norm1(k) + vals * norm1(m)) * np.linalg.norm(vecs, axis=0)
    )
    if args.mtx is not None:
        saved = {
            "eigenvalues": vals.tolist(),
            "scipy_worst_residual": float(res.max()),
            "seconds": first,
        }
        (args.mtx / "scipy.json").write_text(json.dumps(saved) + "\n")
    rel_err = float(np.max(np.abs(vals - want) / want)) if want is not None else float("nan")
    if rel_err > 1e-8:
        raise SystemExit(f"SciPy eigenvalues off the reference ones by {rel_err:e}")
    times = [first] if args.reps <= 1 else []
    for _ in range(args.reps if args.reps > 1 else 0):
        t0 = time.perf_counter()
        run()
        times.append(time.perf_counter() - t0)
    print(
        json.dumps(
            {
                "dofs": k.shape[0],
                "nnz": int(k.nnz),
                "modes": args.modes,
                "median_ms": 1e3 * statistics.median(times),
                "min_ms": 1e3 * min(times),
                "reps": len(times),
                ("max_rel_diff_vs_quell" if args.mtx else "max_rel_error_vs_analytical"): rel_err,
                "scipy_worst_residual": float(res.max()),
                "quell_worst_residual": max(quell["residuals"]) if quell else None,
                "quell_seconds_untimed_run": quell["seconds"] if quell else None,
                "scipy": scipy.__version__,
                "numpy": np.__version__,
                "python": platform.python_version(),
            }
        )
    )


if __name__ == "__main__":
    main()
