#!/usr/bin/env python3
"""quell's Python package timed against python-control and SciPy, in one process.

* the paper's study: `quell.run_study(paper)` (config parsed, plant built,
  ZOH, 3 designs, results dict) and `Study.run()` on a study built once,
  against the same study written with python-control (`c2d`, `dlqr`, the
  10 000-step loop: `study_control` of scripts/bench/paper_study.py);
* `quell.dlqr` against `control.dlqr` on the paper's 4-state plant
  (location 3), and against SciPy's `solve_discrete_are` + the gain on a
  24-state cantilever (12 modes of docs/examples/cantilever-one-patch.json,
  Q = blockdiag(Ω², I), R = 1e-8).

Each call is run once untimed, then in rounds until --min-time seconds have
passed; the median per call over the rounds is printed as JSON (µs). If the
Rust `paper_study` bench has run (target/criterion/paper_study/new/estimates.json)
its median is read for the ratio.

    target/python-venv/bin/python scripts/bench/python_quell.py [--min-time 2]
"""

from __future__ import annotations

import argparse
import json
import os
import pathlib
import platform
import statistics
import sys
import time

for var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS", "RAYON_NUM_THREADS"):
    os.environ.setdefault(var, "1")

import control  # noqa: E402
import numpy as np  # noqa: E402
import scipy  # noqa: E402
import scipy.linalg as sl  # noqa: E402

import quell  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "scripts" / "bench"))
import paper_study  # noqa: E402

PAPER = ROOT / "docs" / "examples" / "paper.json"
BEAM = ROOT / "docs" / "examples" / "cantilever-one-patch.json"


def timed(name: str, fn, min_time: float, per_round: int) -> dict:
    """Median µs per call of `fn` over rounds of `per_round` calls."""
    fn()
    rounds = []
    start = time.perf_counter()
    while len(rounds) < 5 or time.perf_counter() - start < min_time:
        t0 = time.perf_counter()
        for _ in range(per_round):
            fn()
        rounds.append((time.perf_counter() - t0) / per_round)
    median = statistics.median(rounds) * 1e6
    print(f"{name}: median {median:.2f} us ({len(rounds)} rounds of {per_round})", file=sys.stderr)
    return {"name": name, "median_us": median, "min_us": min(rounds) * 1e6, "rounds": len(rounds)}


def rust_paper_study_us() -> float | None:
    home = os.environ.get("CRITERION_HOME") or ROOT / "target" / "criterion"
    est = pathlib.Path(home) / "paper_study" / "new" / "estimates.json"
    if not est.exists():
        return None
    return json.loads(est.read_text())["median"]["point_estimate"] / 1e3


def beam_24_states():
    """The cantilever with 12 modes: its discrete (A, B) at one patch, Q, R."""
    config = json.loads(BEAM.read_text())
    config["plant"]["beam"]["modes"] = 12
    study = quell.Study(config)
    d = study.design([1])
    model = study.model
    q = sl.block_diag(model.stiffness, model.mass)
    return d.a, d.b, q, np.array([[1e-8]])


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--min-time", type=float, default=2.0, help="least seconds per measurement")
    args = ap.parse_args()
    t = args.min_time

    study = quell.Study(PAPER)
    js_q = [e["cost"] for e in sorted(quell.run_study(PAPER)["evaluated"], key=lambda e: e["locations"])]
    js_c, _ = paper_study.study_control()
    agree = max(abs(a - b) / b for a, b in zip(js_q, js_c))
    assert agree < 1e-6, (js_q, js_c)

    d = study.design([3])
    eye4, r4 = np.eye(4), np.array([[0.01]])
    a24, b24, q24, r24 = beam_24_states()

    def scipy_dlqr():
        x = sl.solve_discrete_are(a24, b24, q24, r24)
        return sl.solve(r24 + b24.T @ x @ b24, b24.T @ x @ a24)

    k_s = scipy_dlqr()
    k_q, _, _ = quell.dlqr(a24, b24, q24, r24)
    beam_agree = float(np.linalg.norm(k_q - k_s) / np.linalg.norm(k_s))

    rows = [
        timed("quell.run_study(paper)", lambda: quell.run_study(PAPER), t, 200),
        timed("Study(paper).run()", study.run, t, 200),
        timed("python-control paper study", paper_study.study_control, t, 1),
        timed("quell.dlqr paper (4 states)", lambda: quell.dlqr(d.a, d.b, eye4, r4), t, 2000),
        timed("control.dlqr paper (4 states)", lambda: control.dlqr(d.a, d.b, eye4, r4), t, 100),
        timed("quell.dlqr beam (24 states)", lambda: quell.dlqr(a24, b24, q24, r24), t, 200),
        timed("SciPy solve_discrete_are + gain (24 states)", scipy_dlqr, t, 20),
    ]
    med = {r["name"]: r["median_us"] for r in rows}
    rust = rust_paper_study_us()
    out = {
        "python": platform.python_version(),
        "numpy": np.__version__,
        "scipy": scipy.__version__,
        "control": control.__version__,
        "quell": quell.__version__,
        "paper_j_max_rel_diff_vs_control": agree,
        "beam_gain_rel_diff_vs_scipy": beam_agree,
        "rust_paper_study_us": rust,
        "ratios": {
            "control_study / run_study": med["python-control paper study"] / med["quell.run_study(paper)"],
            "control_study / Study.run": med["python-control paper study"] / med["Study(paper).run()"],
            "run_study / rust paper_study": rust and med["quell.run_study(paper)"] / rust,
            "Study.run / rust paper_study": rust and med["Study(paper).run()"] / rust,
            "control.dlqr / quell.dlqr (4)": med["control.dlqr paper (4 states)"] / med["quell.dlqr paper (4 states)"],
            "scipy / quell.dlqr (24)": med["SciPy solve_discrete_are + gain (24 states)"] / med["quell.dlqr beam (24 states)"],
        },
        "measurements": rows,
    }
    json.dump(out, sys.stdout, indent=2)
    sys.stdout.write("\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
