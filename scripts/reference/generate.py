#!/usr/bin/env python3
"""Reference fixtures for quell's integration tests, computed with SciPy and
python-control.

Writes, into tests/fixtures/ (relative to the repository root):

* paper.json          the paper's two-mass plant: G, H, ZOH A and B, DARE P,
                      LQR gain K (SciPy and python-control), closed-loop
                      spectral radius and the criterion J for locations 1, 2, 3;
* expm.json           scipy.linalg.expm of seeded random and badly scaled
                      matrices, with scipy.linalg.expm_cond of each;
* random_chains.json  seeded random spring-mass-damper chains, every placement
                      of one or two actuators: A, B, P, K, J, spectral radius,
                      and the best placement;
* beams.json          Euler-Bernoulli beams with piezo patches (beams.py): quell
                      study configs, natural frequencies, ZOH A and B, P, K and
                      J of three criteria per placement and initial state, with
                      an mpmath reference (beams_mp.py) for the cantilever.

Matrices are stored as lists of rows (row-major). Floats are written with
Python's repr, which round-trips exactly. Run through run.sh, which pins the
package versions; for those versions the output is deterministic on one
machine, and equal to the last bit or two elsewhere (BLAS kernels differ by
CPU), far inside every tolerance of the tests that read it.
"""

from __future__ import annotations

import itertools
import json
import math
import platform
import sys
from pathlib import Path

import control
import mpmath
import numpy as np
import scipy
import scipy.linalg as sl
from scipy.signal import cont2discrete

sys.path.insert(0, str(Path(__file__).resolve().parent))
import beams  # noqa: E402
import beams_mp  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
OUT = ROOT / "tests" / "fixtures"
SEED = 20_240_611

GENERATOR = {
    "script": "scripts/reference/generate.py",
    "python": platform.python_version(),
    "numpy": np.__version__,
    "scipy": scipy.__version__,
    "control": control.__version__,
    "seed": SEED,
}


# ---------------------------------------------------------------------------
# Plant: the same convention as quell-plant's Chain.
# ---------------------------------------------------------------------------


def assemble(elements: list[float], n: int) -> np.ndarray:
    """Tridiagonal matrix of n+1 elements in series; element e (0-based) joins
    dof e-1 (left, if e >= 1) and dof e (right, if e < n)."""
    m = np.zeros((n, n))
    for e, k in enumerate(elements):
        left = e - 1 if e >= 1 else None
        right = e if e < n else None
        if left is not None:
            m[left, left] += k
        if right is not None:
            m[right, right] += k
        if left is not None and right is not None:
            m[left, right] -= k
            m[right, left] -= k
    return m


def influence(n: int) -> np.ndarray:
    """F (n x (n+1)): element e (1-based) pushes mass e with +1, mass e-1 with -1."""
    f = np.zeros((n, n + 1))
    for e in range(1, n + 2):
        if e <= n:
            f[e - 1, e - 1] = 1.0
        if e >= 2:
            f[e - 2, e - 1] = -1.0
    return f


def state_space(masses, stiffness, damping, locations):
    """G = [[0, I], [-M^-1 K, -M^-1 C]], H = [[0], [M^-1 F[:, locations-1]]]."""
    n = len(masses)
    minv = np.diag(1.0 / np.asarray(masses, dtype=float))
    k = assemble(stiffness, n)
    c = assemble(damping, n)
    g = np.zeros((2 * n, 2 * n))
    g[:n, n:] = np.eye(n)
    g[n:, :n] = -minv @ k
    g[n:, n:] = -minv @ c
    f = influence(n)[:, [loc - 1 for loc in locations]]
    h = np.zeros((2 * n, len(locations)))
    h[n:, :] = minv @ f
    return g, h


def zoh(g, h, dt):
    n, m = h.shape
    a, b, *_ = cont2discrete((g, h, np.eye(n), np.zeros((n, m))), dt, "zoh")
    return a, b


# One DARE solve and one residual for every fixture (beams.py's).
lqr = beams.dlqr
riccati_residual = beams.riccati_residual


def criterion(phi, x0, samples, dof):
    """J = sum_{k=0}^{N-1} sum_{i<dof} |x_i(k)|, x(k+1) = phi x(k), x(0) included."""
    x = np.array(x0, dtype=float)
    total = 0.0
    for _ in range(samples):
        total += float(np.abs(x[:dof]).sum())
        x = phi @ x
    return total


def spectral_radius(m):
    return float(np.max(np.abs(np.linalg.eigvals(m))))


def mat(m) -> list[list[float]]:
    m = np.atleast_2d(np.asarray(m, dtype=float))
    return [[float(v) for v in row] for row in m]


# ---------------------------------------------------------------------------
# Fixtures
# ---------------------------------------------------------------------------


def paper() -> dict:
    masses = [10.0, 5.0]
    stiffness = [1000.0, 500.0, 1000.0 / 3.0]
    damping = [0.3, 0.25, 0.2]
    dt = 0.001
    samples = 10_000
    x0 = [0.001, 0.0, 0.0, 0.0]
    q = np.eye(4)
    r = np.array([[0.01]])
    g, _ = state_space(masses, stiffness, damping, [1])
    locations = []
    for loc in (1, 2, 3):
        g_loc, h = state_space(masses, stiffness, damping, [loc])
        assert np.array_equal(g, g_loc)
        aug = np.zeros((5, 5))
        aug[:4, :4] = g
        aug[:4, 4:] = h
        a, b = zoh(g, h, dt)
        p, k = lqr(a, b, q, r)
        k_control, _, _ = control.dlqr(a, b, q, r)
        phi = a - b @ k
        locations.append(
            {
                "location": loc,
                "h": mat(h),
                "expm_augmented_dt": mat(sl.expm(aug * dt)),
                "a": mat(a),
                "b": mat(b),
                "p": mat(p),
                "riccati_residual": riccati_residual(a, b, q, r, p),
                "k": mat(k),
                "k_control": mat(k_control),
                "spectral_radius": spectral_radius(phi),
                "j": criterion(phi, x0, samples, 2),
            }
        )
    return {
        "generator": GENERATOR,
        "description": (
            "The paper's two-mass plant (Singhal, Sharma & Mangal): ZOH at dt, "
            "DARE with Q = I, R = 0.01, J = sum over 10000 samples of |x1| + |x2| "
            "from x0. expm_augmented_dt = expm([[G, H], [0, 0]] dt)."
        ),
        "plant": {"masses": masses, "stiffness": stiffness, "damping": damping},
        "dt": dt,
        "samples": samples,
        "x0": x0,
        "q": mat(q),
        "r": mat(r),
        "g": mat(g),
        "expm_g_dt": mat(sl.expm(g * dt)),
        "locations": locations,
    }


def expm_case(name: str, kind: str, a: np.ndarray, exact=None) -> dict:
    e = sl.expm(a)
    assert np.all(np.isfinite(e)), name
    case = {
        "name": name,
        "kind": kind,
        "n": int(a.shape[0]),
        "norm_1": float(np.linalg.norm(a, 1)),
        "cond": float(sl.expm_cond(a)),
        # 1-norm of the LAPACK-balanced (gebal) D^-1 A D: the norm that governs
        # scaling and squaring for badly scaled, diagonalisably similar inputs.
        "balanced_norm_1": float(np.linalg.norm(sl.matrix_balance(a)[0], 1)),
        "input": mat(a),
        "expm": mat(e),
    }
    if exact is not None:
        case["exact"] = mat(exact)
    return case


def random_with_norm(rng, n, norm):
    a = rng.standard_normal((n, n))
    return a * (norm / np.linalg.norm(a, 1))


def expm_cases() -> dict:
    rng = np.random.default_rng(SEED)
    cases = []
    # Random Gaussian matrices scaled to a given 1-norm. Sizes and norms are
    # paired so that e^A stays well inside double range (for n = 1 and 2 the
    # eigenvalues are of the order of the norm itself).
    grid = [
        (1, 1e-3),
        (1, 0.7),
        (1, 250.0),
        (2, 1e-2),
        (2, 3.0),
        (2, 150.0),
        (4, 1e-3),
        (4, 0.2),
        (4, 5.0),
        (8, 0.05),
        (8, 2.0),
        (8, 60.0),
        (16, 1.0),
        (16, 30.0),
        (16, 1e3),
        (30, 1e-2),
        (30, 10.0),
        (30, 1e3),
    ]
    for n, norm in grid:
        cases.append(expm_case(f"random n={n} norm={norm:g}", "random", random_with_norm(rng, n, norm)))

    # Badly scaled: D A D^-1 with D log-spaced over 1e-4 .. 1e4, so
    # e^{D A D^-1} = D e^A D^-1 exactly.
    for n, norm in [(6, 1.0), (10, 4.0)]:
        a = random_with_norm(rng, n, norm)
        d = np.logspace(-4, 4, n)
        scaled = (d[:, None] * a) / d[None, :]
        exact = (d[:, None] * sl.expm(a)) / d[None, :]
        cases.append(expm_case(f"diag-scaled n={n} norm(A)={norm:g}", "badly_scaled", scaled, exact))

    # Jordan-like upper triangular: eigenvalues -1 .. -0.1, superdiagonals 10.
    n = 12
    jordan = np.diag(np.linspace(-1.0, -0.1, n)) + 10.0 * np.eye(n, k=1) + 0.5 * np.eye(n, k=2)
    cases.append(expm_case("upper-triangular Jordan-like n=12", "badly_scaled", jordan))

    # Classic non-normal 2x2 cases with closed forms.
    e1 = math.e
    cases.append(
        expm_case(
            "[[1, 1e4], [0, 1]]",
            "badly_scaled",
            np.array([[1.0, 1e4], [0.0, 1.0]]),
            np.array([[e1, 1e4 * e1], [0.0, e1]]),
        )
    )
    b = 1e6
    cases.append(
        expm_case(
            "[[1, 1e6], [0, -1]] (Al-Mohy & Higham overscaling)",
            "badly_scaled",
            np.array([[1.0, b], [0.0, -1.0]]),
            np.array([[e1, b * math.sinh(1.0)], [0.0, 1.0 / e1]]),
        )
    )
    # Moler & Van Loan (1978): A = [[-49, 24], [-64, 31]], eigenvalues -1, -17.
    v = np.array([[1.0, 3.0], [2.0, 4.0]])
    exact = v @ np.diag([math.exp(-1.0), math.exp(-17.0)]) @ np.linalg.inv(v)
    cases.append(
        expm_case("Moler-Van Loan [[-49, 24], [-64, 31]]", "badly_scaled", np.array([[-49.0, 24.0], [-64.0, 31.0]]), exact)
    )
    # A stiff damped oscillator chain: G dt with stiff springs and heavy damping.
    g, _ = state_space([0.1, 2.0, 10.0], [1e6, 5e4, 2e3, 1e5], [50.0, 5.0, 0.5, 20.0], [1])
    cases.append(expm_case("stiff damped chain G*dt, dt=0.01", "badly_scaled", g * 0.01))
    return {
        "generator": GENERATOR,
        "description": (
            "scipy.linalg.expm of each input; cond is scipy.linalg.expm_cond "
            "(relative condition number, Frobenius norm); balanced_norm_1 is the "
            "1-norm of scipy.linalg.matrix_balance(input); exact, where present, is "
            "a closed form (or D e^A D^-1 for the diagonally scaled cases)."
        ),
        "cases": cases,
    }


def random_chains(count: int = 24) -> dict:
    rng = np.random.default_rng(SEED + 1)
    chains = []
    attempts = 0
    while len(chains) < count:
        attempts += 1
        idx = len(chains)
        n = int(rng.integers(2, 7))
        masses = [float(v) for v in rng.uniform(1.0, 20.0, n)]
        stiffness = [float(v) for v in rng.uniform(100.0, 2000.0, n + 1)]
        damping = [float(v) for v in rng.uniform(0.05, 2.0, n + 1)]
        dt = float(rng.choice([0.001, 0.002, 0.003, 0.005]))
        actuators = 1 if idx % 2 == 0 else 2
        qdiag = [float(v) for v in rng.uniform(0.1, 10.0, 2 * n)]
        r_scalar = float(rng.uniform(1e-3, 1.0))
        x0 = [float(v) for v in rng.uniform(-1e-3, 1e-3, n)] + [0.0] * n
        samples = int(rng.integers(2000, 5001))
        horizon = samples * dt
        assert round(horizon / dt) == samples
        q = np.diag(qdiag)
        r = r_scalar * np.eye(actuators)
        placements = []
        for locs in itertools.combinations(range(1, n + 2), actuators):
            g, h = state_space(masses, stiffness, damping, list(locs))
            a, b = zoh(g, h, dt)
            p, k = lqr(a, b, q, r)
            phi = a - b @ k
            rho = spectral_radius(phi)
            assert rho < 1.0
            placements.append(
                {
                    "locations": list(locs),
                    "a": mat(a),
                    "b": mat(b),
                    "p": mat(p),
                    "riccati_residual": riccati_residual(a, b, q, r, p),
                    "k": mat(k),
                    "spectral_radius": rho,
                    "j": criterion(phi, x0, samples, n),
                }
            )
        js = sorted(pl["j"] for pl in placements)
        margin = (js[1] - js[0]) / js[0]
        # The best placement must be well defined: reject near-ties, which a
        # 1e-6 agreement on J could not order.
        if margin < 1e-3:
            continue
        best = min(placements, key=lambda pl: pl["j"])
        chains.append(
            {
                "index": idx,
                "masses": masses,
                "stiffness": stiffness,
                "damping": damping,
                "dt": dt,
                "actuators": actuators,
                "q_diag": qdiag,
                "r": r_scalar,
                "x0": x0,
                "horizon": horizon,
                "samples": samples,
                "placements": placements,
                "best": best["locations"],
                "best_j": best["j"],
                "best_margin": margin,
            }
        )
    return {
        "generator": GENERATOR,
        "description": (
            "Random chains between two walls; every placement of `actuators` "
            "actuators on the n+1 elements (locations 1-based, ascending). Q = "
            "diag(q_diag), R = r I; J = sum over `samples` samples (x0 included) of "
            "sum_i |q_i|. best = argmin J; best_margin = relative gap to the "
            "runner-up (chains with margin < 1e-3 are redrawn)."
        ),
        "attempts": attempts,
        "chains": chains,
    }


# ---------------------------------------------------------------------------
# Output: pretty enough to diff, one matrix row per line.
# ---------------------------------------------------------------------------


def is_matrix(v) -> bool:
    return isinstance(v, list) and v and all(isinstance(row, list) for row in v)


def is_flat(v) -> bool:
    return isinstance(v, list) and all(not isinstance(x, (list, dict)) for x in v)


def dump(v, indent: int = 0) -> str:
    pad = "  " * indent
    inner = "  " * (indent + 1)
    if isinstance(v, dict):
        if not v:
            return "{}"
        items = [f"{inner}{json.dumps(k)}: {dump(x, indent + 1)}" for k, x in v.items()]
        return "{\n" + ",\n".join(items) + "\n" + pad + "}"
    if is_flat(v):
        return json.dumps(v, allow_nan=False)
    if is_matrix(v) and all(is_flat(row) for row in v):
        rows = [inner + json.dumps(row, allow_nan=False) for row in v]
        return "[\n" + ",\n".join(rows) + "\n" + pad + "]"
    if isinstance(v, list):
        items = [inner + dump(x, indent + 1) for x in v]
        return "[\n" + ",\n".join(items) + "\n" + pad + "]"
    return json.dumps(v, allow_nan=False)


def write(name: str, data: dict) -> None:
    OUT.mkdir(parents=True, exist_ok=True)
    path = OUT / name
    path.write_text(dump(data) + "\n")
    print(f"wrote {path.relative_to(ROOT)} ({path.stat().st_size} bytes)", file=sys.stderr)


def main() -> None:
    write("paper.json", paper())
    write("expm.json", expm_cases())
    write("random_chains.json", random_chains())
    write("beams.json", beam_fixture())


def beam_fixture() -> dict:
    data = beams.fixture({**GENERATOR, "mpmath": mpmath.__version__}, SEED + 2)
    # The mpmath reference for the cantilever cases (every placement, every
    # initial state): where SciPy and quell differ, it says who is nearer.
    for case in data["cases"]:
        if case["config"]["plant"]["beam"]["supports"] == "clamped-free":
            states = range(len(case["initial_states"]))
            placements = [pl["locations"] for pl in case["placements"]]
            case["mpmath"] = beams_mp.reference(case, placements, list(states))
    return data


if __name__ == "__main__":
    main()
