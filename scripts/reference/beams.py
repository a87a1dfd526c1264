"""Euler–Bernoulli beams with piezoelectric patches, modally reduced, in
numpy/SciPy: the reference for quell's `plant.beam` studies
(tests/fixtures/beams.json, checked by tests/reference_beams.rs).

Written from the model's specification, not from quell's Rust:

* Nodes 0 … E at x = e·L/E, DOFs (w, θ) node by node; Hermite cubic
  elements of length h = L/E with I = b t³/12, A = b t, the textbook element
  stiffness EI/h³·[…] and consistent mass ρAh/420·[…]. A pinned end removes
  w, a clamped end w and θ; the model lives on the free DOFs in global order.
* A patch on element e (1-based) is the couple Ka·V with
  Ka = E_p d31 b_p (t_b + t_p)/2: load −Ka on θ_(e−1), +Ka on θ_e.
* Modal reduction: K φ = ω² M φ (scipy.linalg.eigh, refined by inverse
  subspace iteration: see lowest_modes), mass-normalised, the r lowest, each mode signed so that its w entry of largest magnitude is
  positive (entries within 1e-9 relative of the largest count as ties; the
  lowest node wins). x = [η; η̇], G = [[0, I], [−Ω², −2ZΩ]],
  H = [[0], [Φᵀ f]], outputs w = Φ_w η at the nodes no support holds.
* ZOH via scipy.linalg.expm of [[G, H], [0, 0]]·dt, DARE with
  scipy.linalg.solve_discrete_are, K = (R + BᵀPB)⁻¹BᵀPA, Φ = A − BK.
* Criteria over k = 0 … N−1, N = round(horizon/dt): Σ|Cx|, Σ(Cx)², x₀ᵀPx₀.
"""

from __future__ import annotations

import math

import numpy as np
import scipy.linalg as sl

SIGN_TIE = 1e-9


# ---------------------------------------------------------------------------
# Finite elements
# ---------------------------------------------------------------------------


def element_matrices(ei, rho_a, h, matrix=np.array):
    """The Hermite cubic element's stiffness and consistent mass; `matrix`
    builds them (np.array here, mp.matrix in beams_mp.py)."""
    ke = ei / h**3 * matrix(
        [
            [12.0, 6 * h, -12.0, 6 * h],
            [6 * h, 4 * h * h, -6 * h, 2 * h * h],
            [-12.0, -6 * h, 12.0, -6 * h],
            [6 * h, 2 * h * h, -6 * h, 4 * h * h],
        ]
    )
    me = rho_a * h / 420.0 * matrix(
        [
            [156.0, 22 * h, 54.0, -13 * h],
            [22 * h, 4 * h * h, 13 * h, -3 * h * h],
            [54.0, 13 * h, 156.0, -22 * h],
            [-13 * h, -3 * h * h, -22 * h, 4 * h * h],
        ]
    )
    return ke, me


def held_dofs(supports: str, elements: int) -> set[int]:
    """Global DOF indices (2·node for w, 2·node+1 for θ) removed by the supports."""
    left, right = supports.split("-")
    held = set()
    for word, node in ((left, 0), (right, elements)):
        if word in ("pinned", "clamped"):
            held.add(2 * node)
        if word == "clamped":
            held.add(2 * node + 1)
        if word not in ("pinned", "clamped", "free"):
            raise ValueError(f"unknown support {word!r}")
    return held


class BeamFE:
    """The free-DOF FE model of a beam config (`plant.beam`)."""

    def __init__(self, beam: dict):
        self.cfg = beam
        length, b, t = beam["length"], beam["width"], beam["thickness"]
        e_mod, rho = beam["youngs_modulus"], beam["density"]
        ne = beam["elements"]
        self.elements = ne
        self.h = length / ne
        ei = e_mod * b * t**3 / 12.0
        rho_a = rho * b * t
        ke, me = element_matrices(ei, rho_a, self.h)
        ndof = 2 * (ne + 1)
        kg = np.zeros((ndof, ndof))
        mg = np.zeros((ndof, ndof))
        for e in range(ne):
            s = slice(2 * e, 2 * e + 4)
            kg[s, s] += ke
            mg[s, s] += me
        held = held_dofs(beam["supports"], ne)
        self.free = [d for d in range(ndof) if d not in held]
        self.k = kg[np.ix_(self.free, self.free)]
        self.m = mg[np.ix_(self.free, self.free)]
        # Displacement outputs: w at every node no support holds.
        self.w_nodes = [n for n in range(ne + 1) if 2 * n not in held]
        self.w_rows = [self.free.index(2 * n) for n in self.w_nodes]
        patch = beam["patch"]
        bp = patch.get("width", b)
        self.ka = patch["youngs_modulus"] * patch["d31"] * bp * (t + patch["thickness"]) / 2.0

    def patch_load(self, element: int) -> np.ndarray:
        """f (free DOFs) of a unit voltage on element e (1-based)."""
        f = np.zeros(len(self.free))
        for node, sign in ((element - 1, -1.0), (element, 1.0)):
            dof = 2 * node + 1
            if dof in self.free:
                f[self.free.index(dof)] += sign * self.ka
        return f

    def static_deflection(self, node: int, force: float) -> np.ndarray:
        if node not in self.w_nodes:
            raise ValueError(f"node {node} is held")
        f = np.zeros(len(self.free))
        f[self.free.index(2 * node)] = force
        return sl.solve(self.k, f, assume_a="pos")


# ---------------------------------------------------------------------------
# Modal model
# ---------------------------------------------------------------------------


def sign_modes(phi: np.ndarray, w_rows: list[int]):
    """Signs each column so its largest-magnitude w entry is positive (ties
    within SIGN_TIE relative: the lowest node). Returns the signed modes and,
    per mode, whether a tie decided (and the relative gap to the runner-up
    otherwise)."""
    phi = phi.copy()
    ties, gaps = [], []
    for i in range(phi.shape[1]):
        w = phi[w_rows, i]
        mags = np.abs(w)
        top = mags.max()
        tied = [j for j in range(len(w)) if mags[j] >= top * (1.0 - SIGN_TIE)]
        j = tied[0]
        if w[j] < 0:
            phi[:, i] = -phi[:, i]
        ties.append(len(tied) > 1)
        others = np.delete(mags, tied)
        gaps.append(float((top - others.max()) / top) if others.size else 1.0)
    return phi, ties, gaps


# x87 extended precision (64-bit significand) where the platform has it
# (x86-64 Linux); only the stiffness solves of the refinement use it.
LD = np.longdouble


def cholesky_ld(a: np.ndarray) -> np.ndarray:
    """Lower Cholesky factor of a in LD (numpy has no extended-precision LAPACK)."""
    a = a.astype(LD)
    n = a.shape[0]
    ell = np.zeros_like(a)
    for j in range(n):
        ell[j, j] = np.sqrt(a[j, j] - ell[j, :j] @ ell[j, :j])
        ell[j + 1 :, j] = (a[j + 1 :, j] - ell[j + 1 :, :j] @ ell[j, :j]) / ell[j, j]
    return ell


def cho_solve_ld(ell: np.ndarray, b: np.ndarray) -> np.ndarray:
    b = b.astype(LD)
    y = np.zeros_like(b)
    for i in range(ell.shape[0]):
        y[i] = (b[i] - ell[i, :i] @ y[:i]) / ell[i, i]
    x = np.zeros_like(b)
    for i in reversed(range(ell.shape[0])):
        x[i] = (y[i] - ell[i + 1 :, i] @ x[i + 1 :]) / ell[i, i]
    return x


def lowest_modes(k: np.ndarray, m: np.ndarray, r: int, guard: int = 2, steps: int = 2):
    """The r lowest eigenpairs of K φ = λ M φ, φᵀMφ = I.

    scipy.linalg.eigh alone is backward stable, so it gets λᵢ only to about
    u·λ_max/λᵢ relative: 1.7e-9 for a 20-element cantilever's first mode
    (λ_max/λ₁ = 4.6e7), while rounding the assembled K and M moves λ₁ by 1e-13
    (both measured against mpmath, beams_mp.py). So eigh's r + guard lowest
    vectors start `steps` of inverse subspace iteration Y = K⁻¹ M Φ, with the
    solves in extended precision (the cancellation in K y is what loses the
    digits), each followed by Rayleigh–Ritz on (YᵀMΦ, YᵀMY) = (YᵀKY, YᵀMY)
    in float64, whose spread is only λ_(r+guard)/λ₁."""
    if np.finfo(LD).nmant <= np.finfo(float).nmant:
        raise RuntimeError("np.longdouble is float64 here: the mode refinement needs a wider type")
    lam, vec = sl.eigh(k, m)
    p = min(r + guard, k.shape[0])
    phi = vec[:, :p]
    ell = cholesky_ld(k)
    m_ld = m.astype(LD)
    for _ in range(steps):
        y = cho_solve_ld(ell, m_ld @ phi)
        kr = np.asarray(y.T @ m_ld @ phi, dtype=float)
        mr = np.asarray(y.T @ m_ld @ y, dtype=float)
        lam_r, z = sl.eigh((kr + kr.T) / 2, (mr + mr.T) / 2)
        phi = np.asarray(y @ z, dtype=float)
        phi = phi / np.sqrt(np.einsum("ij,ik,kj->j", phi, m, phi))
    return lam, lam_r[:r], phi[:, :r]


class ModalBeam:
    """The reduced model of a `plant.beam` config."""

    def __init__(self, beam: dict):
        self.fe = BeamFE(beam)
        r = beam["modes"]
        self.all_eigenvalues, lam, vec = lowest_modes(self.fe.k, self.fe.m, r)
        self.phi, self.sign_ties, self.sign_gaps = sign_modes(vec, self.fe.w_rows)
        self.omega = np.sqrt(lam)
        self.r = r
        z = beam["damping_ratio"]
        self.zeta = np.full(r, float(z)) if np.isscalar(z) else np.asarray(z, dtype=float)
        assert self.zeta.shape == (r,)
        self.phi_w = self.phi[self.fe.w_rows, :]

    @property
    def frequencies_hz(self) -> np.ndarray:
        return self.omega / (2 * math.pi)

    def g(self) -> np.ndarray:
        r = self.r
        g = np.zeros((2 * r, 2 * r))
        g[:r, r:] = np.eye(r)
        g[r:, :r] = -np.diag(self.omega**2)
        g[r:, r:] = -np.diag(2 * self.zeta * self.omega)
        return g

    def h(self, locations) -> np.ndarray:
        f = np.column_stack([self.fe.patch_load(e) for e in sorted(locations)])
        h = np.zeros((2 * self.r, f.shape[1]))
        h[self.r :, :] = self.phi.T @ f
        return h

    def c(self) -> np.ndarray:
        return np.hstack([self.phi_w, np.zeros_like(self.phi_w)])

    def energy_q(self) -> np.ndarray:
        return sl.block_diag(np.diag(self.omega**2), np.eye(self.r))

    def initial_state(self, spec: dict) -> np.ndarray:
        x0 = np.zeros(2 * self.r)
        if "mode" in spec:
            i = spec["mode"] - 1  # 1 = the lowest mode
            x0[i] = spec["peak_displacement"] / np.abs(self.phi_w[:, i]).max()
        else:
            load = spec["static_load"]
            ws = self.fe.static_deflection(load["node"], load["force"])
            x0[: self.r] = self.phi.T @ self.fe.m @ ws
        return x0


def zoh(g: np.ndarray, h: np.ndarray, dt: float):
    n, m = h.shape
    aug = np.zeros((n + m, n + m))
    aug[:n, :n] = g
    aug[:n, n:] = h
    e = sl.expm(aug * dt)
    return e[:n, :n], e[:n, n:]


def dlqr(a, b, q, r):
    p = sl.solve_discrete_are(a, b, q, r)
    k = np.linalg.solve(r + b.T @ p @ b, b.T @ p @ a)
    return p, k


def riccati_residual(a, b, q, r, p) -> float:
    pa, pb = p @ a, p @ b
    gain = np.linalg.solve(r + b.T @ pb, b.T @ pa)
    res = a.T @ pa - p - (a.T @ pb) @ gain + q
    return float(np.linalg.norm(res) / np.linalg.norm(p))


def sums(phi, c, x0, samples):
    """(Σ_k Σ_i |(C x(k))_i|, Σ_k Σ_i (C x(k))_i²) over k = 0 … N−1."""
    x = np.array(x0, dtype=float)
    s_abs = 0.0
    s_sq = 0.0
    for _ in range(samples):
        y = c @ x
        s_abs += float(np.abs(y).sum())
        s_sq += float((y * y).sum())
        x = phi @ x
    return s_abs, s_sq


def dare_sensitivity(a, b, q, r, p, rng, trials: int = 4, delta: float = 1e-8) -> float:
    """Empirical relative condition of P = dare(A, B): max over random
    relative perturbations of size δ of A and B of ‖ΔP‖_F / (‖P‖_F δ)."""
    worst = 0.0
    for _ in range(trials):
        da = a * (1 + delta * rng.standard_normal(a.shape))
        db = b * (1 + delta * rng.standard_normal(b.shape))
        pp = sl.solve_discrete_are(da, db, q, r)
        worst = max(worst, float(np.linalg.norm(pp - p) / np.linalg.norm(p) / delta))
    return worst


# ---------------------------------------------------------------------------
# Fixture
# ---------------------------------------------------------------------------

CRITERIA = ("sum_abs_displacement", "sum_squared_displacement", "quadratic_cost")


def base_config(beam: dict, candidates, count, dt, r, horizon, initial_state) -> dict:
    return {
        "plant": {"beam": beam},
        "actuators": {"candidates": list(candidates), "count": count},
        "control": {"dt": dt, "q": "energy", "r": r},
        "simulation": {"horizon": horizon, "initial_state": initial_state},
        "criterion": "sum_abs_displacement",
        "search": {"strategy": "exhaustive"},
    }


ALUMINIUM_PATCH = {"youngs_modulus": 63e9, "d31": -1.71e-10, "thickness": 0.0005, "width": 0.02}


def cases() -> list[dict]:
    cantilever = {
        "length": 0.5,
        "width": 0.02,
        "thickness": 0.002,
        "youngs_modulus": 70e9,
        "density": 2700,
        "supports": "clamped-free",
        "elements": 20,
        "modes": 6,
        "damping_ratio": 0.01,
        "patch": dict(ALUMINIUM_PATCH),
    }
    cantilever_states = [
        {"static_load": {"node": 20, "force": 0.05}},
        {"static_load": {"node": 10, "force": -0.2}},
        {"mode": 1, "peak_displacement": 0.001},
        {"mode": 3, "peak_displacement": 0.0005},
    ]
    pinned = {
        "length": 0.6,
        "width": 0.025,
        "thickness": 0.003,
        "youngs_modulus": 70e9,
        "density": 2700,
        "supports": "pinned-pinned",
        "elements": 10,
        "modes": 4,
        "damping_ratio": [0.01, 0.02, 0.015, 0.03],
        "patch": {"youngs_modulus": 63e9, "d31": -1.71e-10, "thickness": 0.0005, "width": 0.02},
    }
    # Symmetric about the midspan (node 5), so the mirror placements 2 and 9
    # give equal J; mode 2 is antisymmetric, which leaves J symmetric too.
    pinned_states = [
        {"static_load": {"node": 5, "force": 0.5}},
        {"mode": 1, "peak_displacement": 0.001},
        {"mode": 2, "peak_displacement": 0.001},
    ]
    clamped = {
        "length": 0.8,
        "width": 0.03,
        "thickness": 0.003,
        "youngs_modulus": 200e9,
        "density": 7850,
        "supports": "clamped-clamped",
        "elements": 12,
        "modes": 5,
        "damping_ratio": 0.02,
        # No width: the patch is as wide as the beam.
        "patch": {"youngs_modulus": 63e9, "d31": -1.71e-10, "thickness": 0.0005},
    }
    clamped_states = [
        {"static_load": {"node": 4, "force": 1.0}},
        {"mode": 2, "peak_displacement": 0.0005},
    ]
    propped = {
        "length": 0.7,
        "width": 0.02,
        "thickness": 0.0025,
        "youngs_modulus": 70e9,
        "density": 2700,
        "supports": "clamped-pinned",
        "elements": 14,
        "modes": 5,
        "damping_ratio": 0.005,
        "patch": {"youngs_modulus": 63e9, "d31": -1.71e-10, "thickness": 0.0004, "width": 0.015},
    }
    propped_states = [
        {"static_load": {"node": 8, "force": 0.3}},
        {"mode": 1, "peak_displacement": 0.002},
    ]
    return [
        {
            "name": "cantilever, one patch",
            "config": base_config(cantilever, [1, 7, 20], 1, 2e-4, 1e-8, 2.0, cantilever_states[0]),
            "placements": [[1], [7], [20]],
            "initial_states": cantilever_states,
        },
        {
            "name": "cantilever, two patches",
            "config": base_config(cantilever, [3, 15], 2, 2e-4, 1e-8, 2.0, cantilever_states[0]),
            "placements": [[3, 15]],
            "initial_states": cantilever_states,
        },
        {
            "name": "pinned-pinned, mirror patches",
            "config": base_config(pinned, [2, 9], 1, 2e-4, 1e-7, 1.5, pinned_states[0]),
            "placements": [[2], [9]],
            "initial_states": pinned_states,
            "mirror_pairs": [{"placements": [[2], [9]], "states": [0, 1, 2]}],
        },
        {
            "name": "clamped-clamped, one patch",
            "config": base_config(clamped, [1, 4, 6, 12], 1, 1e-4, 1e-8, 1.0, clamped_states[0]),
            "placements": [[1], [4], [6], [12]],
            "initial_states": clamped_states,
            # Mirror images; only the mode-2 start is symmetric (node 4 is not midspan).
            "mirror_pairs": [{"placements": [[1], [12]], "states": [1]}],
        },
        {
            "name": "clamped-clamped, two patches",
            "config": base_config(clamped, [2, 5, 11], 2, 1e-4, 1e-8, 1.0, clamped_states[0]),
            "placements": [[2, 5], [2, 11], [5, 11]],
            "initial_states": clamped_states,
        },
        {
            "name": "clamped-pinned, one patch",
            "config": base_config(propped, [1, 5, 14], 1, 2e-4, 3e-8, 2.0, propped_states[0]),
            "placements": [[1], [5], [14]],
            "initial_states": propped_states,
        },
    ]


def design(model: ModalBeam, locs, dt, r, x0s, samples) -> dict:
    """ZOH, DLQR and the three criteria of one placement."""
    a, b = zoh(model.g(), model.h(locs), dt)
    p, k = dlqr(a, b, model.energy_q(), r)
    phi = a - b @ k
    c = model.c()
    j = {name: [] for name in CRITERIA}
    for x0 in x0s:
        s_abs, s_sq = sums(phi, c, x0, samples)
        j["sum_abs_displacement"].append(s_abs)
        j["sum_squared_displacement"].append(s_sq)
        j["quadratic_cost"].append(float(x0 @ p @ x0))
    rho = float(np.max(np.abs(np.linalg.eigvals(phi))))
    return {"a": a, "b": b, "p": p, "k": k, "j": j, "spectral_radius": rho}


def mat(m) -> list[list[float]]:
    m = np.atleast_2d(np.asarray(m, dtype=float))
    return [[float(v) for v in row] for row in m]


def build_case(spec: dict, rng) -> dict:
    cfg = spec["config"]
    beam = cfg["plant"]["beam"]
    model = ModalBeam(beam)
    dt = cfg["control"]["dt"]
    samples = round(cfg["simulation"]["horizon"] / dt)
    count = cfg["actuators"]["count"]
    r = cfg["control"]["r"] * np.eye(count)
    x0s = [model.initial_state(s) for s in spec["initial_states"]]
    placements = []
    for locs in spec["placements"]:
        assert len(locs) == count and all(l in cfg["actuators"]["candidates"] for l in locs)
        h = model.h(locs)
        d = design(model, locs, dt, r, x0s, samples)
        assert d["spectral_radius"] < 1.0, (spec["name"], locs, d["spectral_radius"])
        a, b, p = d["a"], d["b"], d["p"]
        placements.append(
            {
                "locations": sorted(locs),
                "h": mat(h),
                "a": mat(a),
                "b": mat(b),
                "p": mat(p),
                "k": mat(d["k"]),
                "riccati_residual": riccati_residual(a, b, model.energy_q(), r, p),
                "dare_sensitivity": dare_sensitivity(a, b, model.energy_q(), r, p, rng),
                "spectral_radius": d["spectral_radius"],
                "j": d["j"],
            }
        )
    for pair in spec.get("mirror_pairs", []):
        js = [next(pl["j"] for pl in placements if pl["locations"] == loc) for loc in pair["placements"]]
        for name in CRITERIA:
            for i in pair["states"]:
                u, v = js[0][name][i], js[1][name][i]
                assert abs(u - v) <= 1e-9 * abs(u), (spec["name"], pair, name, u, v)
    lam = model.all_eigenvalues
    return {
        "name": spec["name"],
        "config": cfg,
        "free_dofs": len(model.fe.free),
        "displacement_nodes": model.fe.w_nodes,
        "ka": model.fe.ka,
        "samples": samples,
        "natural_frequencies_hz": [float(v) for v in model.frequencies_hz],
        # λ_max / λ_i of the full FE model: ×u, the relative error bound of a
        # backward-stable dense eigensolver for λ_i (f_i: half that), which
        # lowest_modes' refinement improves on.
        "eigen_spread": [float(lam[-1] / v) for v in lam[: model.r]],
        "sign_ties": model.sign_ties,
        "sign_gaps": model.sign_gaps,
        "mode_displacements": mat(model.phi_w),
        "q": "energy",
        "initial_states": spec["initial_states"],
        "x0": [[float(v) for v in x0] for x0 in x0s],
        "mirror_pairs": spec.get("mirror_pairs", []),
        "placements": placements,
    }


def fixture(generator: dict, seed: int) -> dict:
    rng = np.random.default_rng(seed)
    return {
        "generator": generator,
        "description": (
            "Euler-Bernoulli beams with piezo patches, modally reduced (numpy/SciPy, "
            "written from the spec in scripts/reference/beams.py). Per case: the quell "
            "study config, the kept natural frequencies (Hz), Phi_w (mode_displacements, "
            "displacement nodes x modes), x0 of each initial_states entry, and per "
            "placement H, ZOH A and B (expm of the augmented matrix), P "
            "(solve_discrete_are, Q = blkdiag(Omega^2, I), R = r I), K, the closed-loop "
            "spectral radius, and J[criterion][initial state] for sum_abs_displacement, "
            "sum_squared_displacement and quadratic_cost. Modes are signed so the w entry "
            "of largest magnitude is positive (ties within 1e-9: lowest node); sign_ties "
            "says where a tie decided, so B, P, K there depend on the tie rule."
        ),
        "cases": [build_case(spec, rng) for spec in cases()],
    }
