#!/usr/bin/env python3
"""quell's beam study (docs/examples/cantilever-one-patch.json) timed with
python-control and with SciPy, for `cargo xtask bench-compare`.

The beam is built by scripts/reference/beams.py (an independent numpy model
written from the spec; tests/reference_beams.rs checks quell against it):
Hermite elements, consistent mass, modal reduction to the config's modes,
x = [eta; eta'], outputs w = Phi_w eta at every free node, Q = "energy"
(blkdiag(Omega^2, I)), R = r I, x0 from the static load.

One *study* is what `cargo bench --bench study -- beam_study` times in quell
(`Study::run(None)`): for each placement (every `count`-subset of the
candidates, in lexicographic order), discretise (ZOH at dt), design the LQR
gain, simulate the closed loop x(k+1) = (A - BK) x(k) for N = round(horizon/dt)
samples (x(0) included) and sum J = sum_k sum_nodes |w(k)|; then pick the
placement with the least J. Building the modal model is not timed (quell
builds it, and its ZOH, when the Study is constructed).

* python-control: control.ss, control.c2d(sys, dt, 'zoh'), control.dlqr, and
  the closed loop as a plain Python loop over numpy vectors.
* SciPy: the ZOH by scipy.linalg.expm of [[G, H], [0, 0]] dt,
  scipy.linalg.solve_discrete_are, K = solve(R + B'PB, B'PA), and
  scipy.signal.dlsim of the unforced closed loop with C = [Phi_w 0].

Each study is run once untimed (that run's J is reported), then repeated until
at least --min-reps repetitions and --min-time seconds have passed; the median
(and minimum) per study is reported in microseconds as one JSON object on
stdout. Progress goes to stderr.

    target/reference-venv/bin/python scripts/bench/beam_study.py [--min-reps 3] [--min-time 5]
        [--config FILE] [--elements E --count K]
"""

from __future__ import annotations

import argparse
import itertools
import json
import platform
import statistics
import sys
import time
from pathlib import Path

import control
import numpy as np
import scipy
import scipy.linalg as sl
import scipy.signal as ss

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "scripts" / "reference"))
import beams  # noqa: E402  (scripts/reference/beams.py, found through sys.path)

DEFAULT_CONFIG = ROOT / "docs" / "examples" / "cantilever-one-patch.json"


def load_config(path: Path, elements: int | None, count: int | None) -> dict:
    """The study config; `elements`/`count` re-mesh the beam with every element a
    candidate and the static load on the tip node, as benches/study.rs does."""
    cfg = json.loads(path.read_text())
    if elements is not None:
        cfg["plant"]["beam"]["elements"] = elements
        cfg["actuators"]["candidates"] = list(range(1, elements + 1))
        cfg["simulation"]["initial_state"]["static_load"]["node"] = elements
    if count is not None:
        cfg["actuators"]["count"] = count
    return cfg


class Problem:
    """Everything a study needs that does not depend on the placement."""

    def __init__(self, cfg: dict):
        if cfg["criterion"] != "sum_abs_displacement" or cfg["control"]["q"] != "energy":
            raise SystemExit("beam_study.py handles sum_abs_displacement with q = 'energy' only")
        self.model = beams.ModalBeam(cfg["plant"]["beam"])
        self.dt = float(cfg["control"]["dt"])
        self.samples = round(cfg["simulation"]["horizon"] / self.dt)
        count = cfg["actuators"]["count"]
        self.placements = [list(p) for p in itertools.combinations(sorted(cfg["actuators"]["candidates"]), count)]
        self.g = self.model.g()
        self.c = self.model.c()
        self.q = self.model.energy_q()
        self.r = float(cfg["control"]["r"]) * np.eye(count)
        self.x0 = self.model.initial_state(cfg["simulation"]["initial_state"])
        # H per placement is part of the model, not of the timed work.
        self.hs = [self.model.h(p) for p in self.placements]

    def best(self, js: list[float]) -> list[int]:
        return self.placements[int(np.argmin(js))]


def study_control(pb: Problem) -> list[float]:
    """The study with python-control; J per placement."""
    js = []
    d = np.zeros((pb.c.shape[0], pb.r.shape[0]))
    for h in pb.hs:
        sys_d = control.c2d(control.ss(pb.g, h, pb.c, d), pb.dt, "zoh")
        k, _, _ = control.dlqr(sys_d.A, sys_d.B, pb.q, pb.r)
        acl = sys_d.A - sys_d.B @ k
        c = pb.c
        x = pb.x0
        j = 0.0
        for _ in range(pb.samples):
            j += np.abs(c @ x).sum()
            x = acl @ x
        js.append(float(j))
    return js


def study_scipy(pb: Problem) -> list[float]:
    """The study with SciPy; J per placement."""
    js = []
    n = pb.g.shape[0]
    u = np.zeros((pb.samples, 1))
    b0 = np.zeros((n, 1))
    d0 = np.zeros((pb.c.shape[0], 1))
    for h in pb.hs:
        a, b = beams.zoh(pb.g, h, pb.dt)
        p = sl.solve_discrete_are(a, b, pb.q, pb.r)
        k = sl.solve(pb.r + b.T @ p @ b, b.T @ p @ a)
        acl = a - b @ k
        _, y, _ = ss.dlsim((acl, b0, pb.c, d0, pb.dt), u, x0=pb.x0)
        js.append(float(np.abs(y).sum()))
    return js


def bench(name: str, study, pb: Problem, min_reps: int, min_time: float) -> dict:
    """Times `study` (after one untimed run) and returns its JSON record."""
    js = study(pb)
    times = []
    start = time.perf_counter()
    while len(times) < min_reps or time.perf_counter() - start < min_time:
        t0 = time.perf_counter()
        study(pb)
        times.append(time.perf_counter() - t0)
    median_us = statistics.median(times) * 1e6
    print(f"{name}: {len(times)} studies, median {median_us / 1e3:.1f} ms", file=sys.stderr)
    record = {
        "name": name,
        "reps": len(times),
        "median_us": median_us,
        "min_us": min(times) * 1e6,
        "placements": pb.placements,
        "j": js,
        "best_placement": pb.best(js),
    }
    if all(len(p) == 1 for p in pb.placements):
        # The single-location form bench-compare reads (as paper_study.py writes it).
        record["locations"] = [p[0] for p in pb.placements]
        record["best"] = pb.best(js)[0]
    return record


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--min-reps", type=int, default=3, help="least repetitions (default 3)")
    ap.add_argument("--min-time", type=float, default=5.0, help="least seconds per implementation (default 5)")
    ap.add_argument("--config", type=Path, default=DEFAULT_CONFIG, help="a plant.beam study config")
    ap.add_argument("--elements", type=int, help="re-mesh: E elements, all candidates, tip load")
    ap.add_argument("--count", type=int, help="patches per placement")
    ap.add_argument(
        "--only", choices=["python-control", "scipy"], help="time one implementation only"
    )
    args = ap.parse_args()
    if args.min_reps < 1 or not args.min_time >= 0:
        ap.error("--min-reps must be >= 1 and --min-time >= 0")
    pb = Problem(load_config(args.config, args.elements, args.count))
    impls = [("python-control", study_control), ("scipy", study_scipy)]
    results = [
        bench(name, f, pb, args.min_reps, args.min_time)
        for name, f in impls
        if args.only in (None, name)
    ]
    out = {
        "python": platform.python_version(),
        "numpy": np.__version__,
        "scipy": scipy.__version__,
        "control": control.__version__,
        "states": int(pb.g.shape[0]),
        "outputs": int(pb.c.shape[0]),
        "samples": pb.samples,
        "dt": pb.dt,
        "implementations": results,
    }
    json.dump(out, sys.stdout, indent=2)
    sys.stdout.write("\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
