"""SciPy reference values of the placement criteria (tests/fixtures/criteria.json).

    bash scripts/reference/run.sh          # creates target/reference-venv once
    target/reference-venv/bin/python scripts/reference/criteria.py

For each case (the paper's chain at its 3 locations, seeded random chains,
a modal cantilever beam with piezo patches) the fixture holds the inputs of
a quell `Design` — G, H (continuous open loop of the placement), K (DLQR,
u = −Kx), Φ = A − BK, C, x(0), N — and, computed independently here:

* W from scipy.linalg.solve_continuous_lyapunov(G, −H Hᵀ) (G W + W Gᵀ + H Hᵀ = 0),
  hac_liu = tr W · exp(mean log eig W), open_loop_h2 = tr(C W Cᵀ);
* the closed loop run with u(k) = −K x(k) recorded: control_effort = Σ u·u,
  peak_input = max |u|, and Σ|Cx|, Σ(Cx)² for the displacement criteria.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np
import scipy
import scipy.linalg as sl

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

import beams  # noqa: E402
import generate  # noqa: E402

SEED = 20240611
OUT = HERE.parent.parent / "tests" / "fixtures" / "criteria.json"


def mat(m) -> list[list[float]]:
    m = np.atleast_2d(np.asarray(m, dtype=float))
    return [[float(v) for v in row] for row in m]


def gramian(g, h):
    w = sl.solve_continuous_lyapunov(g, -h @ h.T)
    w = 0.5 * (w + w.T)
    res = np.linalg.norm(g @ w + w @ g.T + h @ h.T) / (
        2 * np.linalg.norm(g) * np.linalg.norm(w) + np.linalg.norm(h @ h.T)
    )
    return w, float(res)


def run(phi, c, k, x0, samples):
    x = np.array(x0, dtype=float)
    s_abs = s_sq = effort = peak = 0.0
    for _ in range(samples):
        y = c @ x
        u = -k @ x
        s_abs += float(np.abs(y).sum())
        s_sq += float((y * y).sum())
        effort += float(u @ u)
        peak = max(peak, float(np.abs(u).max()))
        x = phi @ x
    return s_abs, s_sq, effort, peak


def case(name, g, h, a, b, q, r, c, x0, samples) -> dict:
    p, k = generate.lqr(a, b, q, r)
    phi = a - b @ k
    w, res = gramian(g, h)
    lam = np.linalg.eigvalsh(w)
    assert lam.min() > 0, (name, lam)
    s_abs, s_sq, effort, peak = run(phi, c, k, x0, samples)
    return {
        "name": name,
        "g": mat(g),
        "h": mat(h),
        "k": mat(k),
        "phi": mat(phi),
        "p": mat(p),
        "c": mat(c),
        "x0": [float(v) for v in x0],
        "samples": samples,
        "lyapunov_residual": res,
        "gramian": mat(w),
        "j": {
            "sum_abs_displacement": s_abs,
            "sum_squared_displacement": s_sq,
            "control_effort": effort,
            "peak_input": peak,
            "hac_liu": float(np.trace(w) * np.exp(np.mean(np.log(lam)))),
            "open_loop_h2": float(np.trace(c @ w @ c.T)),
        },
    }


def chain_case(name, masses, stiffness, damping, locs, dt, q, r, x0, samples) -> dict:
    g, h = generate.state_space(masses, stiffness, damping, locs)
    a, b = generate.zoh(g, h, dt)
    n = len(masses)
    c = np.hstack([np.eye(n), np.zeros((n, n))])
    return case(name, g, h, a, b, q, r, c, x0, samples)


def main() -> None:
    cases = []
    # The paper's chain (docs/examples/paper.json): Q = I, R = 0.01, dt = 1 ms, 10 s.
    paper = dict(masses=[10.0, 5.0], stiffness=[1000.0, 500.0, 1000.0 / 3.0], damping=[0.3, 0.25, 0.2])
    for loc in (1, 2, 3):
        cases.append(
            chain_case(
                f"paper, location {loc}", **paper, locs=[loc], dt=0.001, q=np.eye(4),
                r=np.array([[0.01]]), x0=[0.001, 0.0, 0.0, 0.0], samples=10_000,
            )
        )
    rng = np.random.default_rng(SEED)
    for i in range(4):
        n = int(rng.integers(2, 6))
        masses = [float(v) for v in rng.uniform(1.0, 20.0, n)]
        stiffness = [float(v) for v in rng.uniform(100.0, 2000.0, n + 1)]
        damping = [float(v) for v in rng.uniform(0.05, 2.0, n + 1)]
        m = 1 + i % 2
        locs = sorted(int(v) for v in rng.choice(np.arange(1, n + 2), m, replace=False))
        q = np.diag(rng.uniform(0.1, 10.0, 2 * n))
        r = float(rng.uniform(1e-3, 1.0)) * np.eye(m)
        x0 = [float(v) for v in rng.uniform(-1e-3, 1e-3, n)] + [0.0] * n
        dt = 0.002
        cases.append(
            chain_case(
                f"random chain {i}: {n} masses, locations {locs}", masses, stiffness, damping,
                locs, dt, q, r, x0, int(rng.integers(2000, 4001)),
            )
        )
    # The cantilever of beams.py (20 elements, 6 modes, ζ = 0.01), one patch.
    spec = beams.cases()[0]
    cfg = spec["config"]
    model = beams.ModalBeam(cfg["plant"]["beam"])
    dt = cfg["control"]["dt"]
    samples = round(cfg["simulation"]["horizon"] / dt)
    x0 = model.initial_state(spec["initial_states"][0])
    for locs in spec["placements"]:
        g, h = model.g(), model.h(locs)
        a, b = beams.zoh(g, h, dt)
        r = cfg["control"]["r"] * np.eye(len(locs))
        cases.append(
            case(f"cantilever, patch {locs}", g, h, a, b, model.energy_q(), r, model.c(), x0, samples)
        )
    data = {
        "generator": {"numpy": np.__version__, "scipy": scipy.__version__, "seed": SEED},
        "description": __doc__,
        "cases": cases,
    }
    OUT.write_text(json.dumps(data, indent=1) + "\n")
    for c in cases:
        print(c["name"], {k: f"{v:.6g}" for k, v in c["j"].items()}, f"res {c['lyapunov_residual']:.1e}")


if __name__ == "__main__":
    main()
