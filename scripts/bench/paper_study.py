#!/usr/bin/env python3
"""The paper's placement study (Singhal, Sharma & Mangal), timed with
python-control and with SciPy, for `cargo xtask bench-compare`.

One *study* is what `cargo bench --bench study -- paper_study` times in quell:
for each of the 3 actuator locations, discretise (ZOH, dt = 1 ms), design the
LQR gain (Q = I, R = 0.01), simulate the closed loop x(k+1) = (A - BK) x(k)
from x0 = (0.001, 0, 0, 0) for N = 10 000 samples (x(0) included) and sum
J = sum_k |x1(k)| + |x2(k)|; then pick the location with the least J.

* python-control: control.ss, control.c2d(sys, dt, 'zoh'), control.dlqr, and
  the closed loop as a plain Python loop over numpy 4-vectors.
* SciPy: scipy.signal.cont2discrete, scipy.linalg.solve_discrete_are,
  K = solve(R + B'PB, B'PA), and scipy.signal.dlsim of the unforced closed loop.

Each study is run once untimed, then repeated until at least --min-reps
repetitions and --min-time seconds have passed; the median (and minimum) per
study is reported in microseconds, with J per location, as one JSON object on
stdout. Progress goes to stderr.

    target/reference-venv/bin/python scripts/bench/paper_study.py [--min-reps 20] [--min-time 2]
"""

from __future__ import annotations

import argparse
import json
import platform
import statistics
import sys
import time

import control
import numpy as np
import scipy
import scipy.linalg as sl
import scipy.signal as ss

# The paper's plant: two masses between walls, three springs and dampers.
M1, M2 = 10.0, 5.0
K1, K2, K3 = 1000.0, 500.0, 1000.0 / 3.0
C1, C2, C3 = 0.3, 0.25, 0.2
DT = 1e-3
N = 10_000
LOCATIONS = [1, 2, 3]


def plant() -> tuple[np.ndarray, list[np.ndarray]]:
    """G = [[0, I], [-M^-1 K, -M^-1 C]] and H (4 x 1) for locations 1, 2, 3."""
    m = np.diag([M1, M2])
    k = np.array([[K1 + K2, -K2], [-K2, K2 + K3]])
    c = np.array([[C1 + C2, -C2], [-C2, C2 + C3]])
    minv = np.linalg.inv(m)
    g = np.block([[np.zeros((2, 2)), np.eye(2)], [-minv @ k, -minv @ c]])
    hs = [
        np.array([[0.0], [0.0], [1.0 / M1], [0.0]]),
        np.array([[0.0], [0.0], [-1.0 / M1], [1.0 / M2]]),
        np.array([[0.0], [0.0], [0.0], [-1.0 / M2]]),
    ]
    return g, hs


G, HS = plant()
Q = np.eye(4)
R = np.array([[0.01]])
X0 = np.array([1e-3, 0.0, 0.0, 0.0])
C_OUT = np.eye(4)
D_OUT = np.zeros((4, 1))


def study_control() -> tuple[list[float], int]:
    """The study with python-control; returns J per location and the best location."""
    js = []
    for h in HS:
        sys_c = control.ss(G, h, C_OUT, D_OUT)
        sys_d = control.c2d(sys_c, DT, "zoh")
        k, _, _ = control.dlqr(sys_d.A, sys_d.B, Q, R)
        acl = sys_d.A - sys_d.B @ k
        x = X0
        j = 0.0
        for _ in range(N):
            j += abs(x[0]) + abs(x[1])
            x = acl @ x
        js.append(float(j))
    return js, LOCATIONS[int(np.argmin(js))]


def study_scipy() -> tuple[list[float], int]:
    """The study with SciPy; returns J per location and the best location."""
    js = []
    u = np.zeros((N, 1))
    for h in HS:
        a, b, _, _, _ = ss.cont2discrete((G, h, C_OUT, D_OUT), DT, method="zoh")
        p = sl.solve_discrete_are(a, b, Q, R)
        k = sl.solve(R + b.T @ p @ b, b.T @ p @ a)
        acl = a - b @ k
        _, y, _ = ss.dlsim((acl, np.zeros((4, 1)), C_OUT, D_OUT, DT), u, x0=X0)
        js.append(float(np.abs(y[:, :2]).sum()))
    return js, LOCATIONS[int(np.argmin(js))]


def bench(name: str, study, min_reps: int, min_time: float) -> dict:
    """Times `study` (after one untimed run) and returns its JSON record."""
    js, best = study()
    times = []
    start = time.perf_counter()
    while len(times) < min_reps or time.perf_counter() - start < min_time:
        t0 = time.perf_counter()
        study()
        times.append(time.perf_counter() - t0)
    median_us = statistics.median(times) * 1e6
    print(
        f"{name}: {len(times)} studies, median {median_us:.0f} us",
        file=sys.stderr,
    )
    return {
        "name": name,
        "reps": len(times),
        "median_us": median_us,
        "min_us": min(times) * 1e6,
        "locations": LOCATIONS,
        "j": js,
        "best": best,
    }


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--min-reps", type=int, default=20, help="least repetitions (default 20)")
    ap.add_argument("--min-time", type=float, default=2.0, help="least seconds per implementation (default 2)")
    args = ap.parse_args()
    if args.min_reps < 1 or not args.min_time >= 0:
        ap.error("--min-reps must be >= 1 and --min-time >= 0")
    results = [
        bench("python-control", study_control, args.min_reps, args.min_time),
        bench("scipy", study_scipy, args.min_reps, args.min_time),
    ]
    out = {
        "python": platform.python_version(),
        "numpy": np.__version__,
        "scipy": scipy.__version__,
        "control": control.__version__,
        "samples": N,
        "dt": DT,
        "implementations": results,
    }
    json.dump(out, sys.stdout, indent=2)
    sys.stdout.write("\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
