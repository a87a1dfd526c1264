#!/usr/bin/env python3
"""Reference fixture for quell's output-feedback (LQG) designs:
tests/fixtures/lqg.json, checked by tests/reference_lqg.rs.

Written from the issue's specification, not from quell's Rust, on the
independent beam model of beams.py (and a chain written here):

* Sensors: collocated displacement y_l = f_lᵀ q (modal: (Φᵀ f_l)ᵀ η), or
  displacement / velocity at listed DOFs (a beam's nodes: Φ_w rows).
* Process noise: unit forces at every displacement output, W = σ_w² Γ_d Γ_dᵀ,
  Γ_d the ZOH input matrix of [0; M⁻¹ F_d] (expm of the augmented matrix);
  V = σ_v² I.
* P_e: scipy.linalg.solve_discrete_are on the dual (Aᵀ, Cᵀ, W, V), then
  Newton (defect-correction) steps whose residual is computed in mpmath at
  40 digits and whose Stein correction ΔP = Φ ΔP Φᵀ + Res (Φ = A − LC) is
  solved by scipy.linalg.solve_discrete_lyapunov, until the float64 P stops
  changing; `newton` records the residuals before and after (SciPy alone
  leaves up to ~1e-7 in L on lightly damped beams with small σ_v).
  L = A P Cᵀ (C P Cᵀ + V)⁻¹.
* K: the control DARE the same way (solve_discrete_are + mpmath Newton).
* The LQG loop z = [x; x̂], Φ = [[A, −BK], [LC, A − BK − LC]], z(0) = [x₀; 0]:
  J = Σ_k Σ_i |(C_w x(k))_i| over N samples (a plain loop); lqg_cost =
  tr(Q Σ_xx) + tr(R K Σ_x̂x̂ Kᵀ), Σ = solve_discrete_lyapunov(Φ, blkdiag(W, L V Lᵀ));
  quadratic_cost = z₀ᵀ X z₀, X = solve_discrete_lyapunov(Φᵀ, blkdiag(Q, KᵀRK));
  both Lyapunov solves refined by correction steps with an mpmath residual.

Run: python scripts/reference/lqg.py (numpy, scipy, mpmath; scripts/reference/run.sh runs it).
"""

from __future__ import annotations

import json
import platform
import sys
from pathlib import Path

import mpmath as mp
import numpy as np
import scipy
import scipy.linalg as sl

sys.path.insert(0, str(Path(__file__).resolve().parent))
import beams  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
mp.mp.dps = 40


def mpm(a):
    return mp.matrix([[mp.mpf(float(v)) for v in row] for row in np.atleast_2d(a)])


def tonp(m):
    return np.array([[float(m[i, j]) for j in range(m.cols)] for i in range(m.rows)])


def dual_residual_mp(a, c, w, v, p):
    """Res(P) = A P Aᵀ − P − A P Cᵀ (C P Cᵀ + V)⁻¹ C P Aᵀ + W in mpmath."""
    A, C, W, V, P = (mpm(x) for x in (a, c, w, v, p))
    APCt = A * P * C.T
    S = C * P * C.T + V
    return tonp(A * P * A.T - P - APCt * mp.inverse(S) * APCt.T + W)


def refined_dual_dare(a, c, w, v):
    """SciPy's dual DARE solution, refined by Newton steps with an mpmath residual."""
    p = sl.solve_discrete_are(a.T, c.T, w, v)
    history = []
    for _ in range(4):
        res = dual_residual_mp(a, c, w, v, p)
        history.append(float(np.linalg.norm(res) / np.linalg.norm(p)))
        ell = a @ p @ c.T @ np.linalg.inv(c @ p @ c.T + v)
        phi = a - ell @ c
        dp = sl.solve_discrete_lyapunov(phi, res)
        p = p + (dp + dp.T) / 2
    res = dual_residual_mp(a, c, w, v, p)
    history.append(float(np.linalg.norm(res) / np.linalg.norm(p)))
    ell = a @ p @ c.T @ np.linalg.inv(c @ p @ c.T + v)
    return p, ell, history


def refined_dlqr(a, b, q, r):
    """The control DARE is the dual of (Aᵀ, Bᵀ): the same refinement."""
    p, kt, hist = refined_dual_dare(a.T, b.T, q, r)
    k = np.linalg.solve(r + b.T @ p @ b, b.T @ p @ a)
    return p, k, hist


def zoh_input(g, h, dt):
    return beams.zoh(g, h, dt)


def refined_lyapunov(a, q):
    """X = A X Aᵀ + Q: SciPy's solve_discrete_lyapunov (its bilinear
    method above 10 states loses digits when ρ(A) is near 1), refined by
    correction steps X += dlyap(A, Res) with Res = A X Aᵀ + Q − X in mpmath."""
    x = sl.solve_discrete_lyapunov(a, q)
    A, Q = mpm(a), mpm(q)
    for _ in range(3):
        res = tonp(A * mpm(x) * A.T + Q - mpm(x))
        x = x + sl.solve_discrete_lyapunov(a, res)
        x = (x + x.T) / 2
    return x


def lqg(a, b, k, c_s, ell, w, v, q, r, c_w, x0, samples):
    n = a.shape[0]
    phi = np.block([[a, -b @ k], [ell @ c_s, a - b @ k - ell @ c_s]])
    z = np.concatenate([x0, np.zeros(n)])
    s_abs = 0.0
    for _ in range(samples):
        s_abs += float(np.abs(c_w @ z[:n]).sum())
        z = phi @ z
    xi = sl.block_diag(w, ell @ v @ ell.T)
    sigma = refined_lyapunov(phi, xi)
    lqg_cost = float(np.trace(q @ sigma[:n, :n]) + np.trace(r @ k @ sigma[n:, n:] @ k.T))
    stage = sl.block_diag(q, k.T @ r @ k)
    x = refined_lyapunov(phi.T, stage)
    z0 = np.concatenate([x0, np.zeros(n)])
    return {
        "sum_abs_displacement": s_abs,
        "lqg_cost": lqg_cost,
        "quadratic_cost": float(z0 @ x @ z0),
        "estimator_spectral_radius": float(np.max(np.abs(np.linalg.eigvals(a - ell @ c_s)))),
    }


def mat(m):
    return beams.mat(m)


CANTILEVER = {
    "length": 0.5,
    "width": 0.02,
    "thickness": 0.002,
    "youngs_modulus": 70e9,
    "density": 2700,
    "supports": "clamped-free",
    "elements": 20,
    "modes": 6,
    "damping_ratio": 0.01,
    "patch": dict(beams.ALUMINIUM_PATCH),
}


def beam_case(name, sensors, sigma_w, sigma_v, placements, candidates, count):
    cfg = beams.base_config(CANTILEVER, candidates, count, 2e-4, 1e-8, 2.0,
                            {"static_load": {"node": 20, "force": 0.05}})
    cfg["sensors"] = sensors
    cfg["estimator"] = {"process_noise": {"force_std": sigma_w, "at": "all"},
                        "measurement_noise_std": sigma_v}
    cfg["criteria"] = ["lqg_cost", "quadratic_cost"]
    model = beams.ModalBeam(CANTILEVER)
    dt = cfg["control"]["dt"]
    samples = round(cfg["simulation"]["horizon"] / dt)
    rr = model.r
    # Unit forces at every w node: modal pattern Φ_wᵀ.
    bw = np.zeros((2 * rr, len(model.fe.w_nodes)))
    bw[rr:, :] = model.phi_w.T
    _, gamma_d = zoh_input(model.g(), bw, dt)
    w = sigma_w**2 * gamma_d @ gamma_d.T
    x0 = model.initial_state(cfg["simulation"]["initial_state"])
    q = model.energy_q()
    out = []
    for locs in placements:
        a, b = beams.zoh(model.g(), model.h(locs), dt)
        r = cfg["control"]["r"] * np.eye(len(locs))
        p, k, khist = refined_dlqr(a, b, q, r)
        if "collocated" in sensors:
            f = (model.phi.T @ np.column_stack([model.fe.patch_load(e) for e in sorted(locs)])).T
            kind = sensors["collocated"]
        else:
            idx = [model.fe.w_nodes.index(nd) for nd in sensors["dofs"]]
            f = model.phi_w[idx, :]
            kind = sensors["kind"]
        z = np.zeros_like(f)
        c_s = np.hstack([f, z]) if kind == "displacement" else np.hstack([z, f])
        v = sigma_v**2 * np.eye(c_s.shape[0])
        pe, ell, hist = refined_dual_dare(a, c_s, w, v)
        j = lqg(a, b, k, c_s, ell, w, v, q, r, model.c(), x0, samples)
        out.append({"locations": sorted(locs), "a": mat(a), "c": mat(c_s), "w": mat(w),
                    "v": mat(v), "p_e": mat(pe), "l": mat(ell), "k": mat(k),
                    "newton_residuals": hist, "lqr_newton_residuals": khist, "j": j})
    return {"name": name, "config": cfg, "placements": out}


def chain_case():
    m = np.diag([10.0, 5.0])
    ks = [1000.0, 500.0, 1000.0 / 3.0]
    cs = [0.3, 0.25, 0.2]

    def assemble(e):
        n = 2
        out = np.zeros((n, n))
        for i, v in enumerate(e):  # element i joins mass i−1 and mass i
            for a_, b_ in ((i - 1, i - 1), (i, i)):
                if 0 <= a_ < n:
                    out[a_, b_] += v
            if 0 <= i - 1 and i < n:
                out[i - 1, i] -= v
                out[i, i - 1] -= v
        return out

    kk, cc = assemble(ks), assemble(cs)
    minv = np.linalg.inv(m)
    g = np.block([[np.zeros((2, 2)), np.eye(2)], [-minv @ kk, -minv @ cc]])

    def pattern(e):  # element e (1-based) pushes mass e with +1 and mass e−1 with −1
        f = np.zeros(2)
        if e <= 2:
            f[e - 1] += 1.0
        if e >= 2:
            f[e - 2] -= 1.0
        return f

    dt = 1e-3
    cfg = {
        "plant": {"chain": {"masses": [10, 5], "stiffness": [1000, 500, 1000 / 3],
                            "damping": [0.3, 0.25, 0.2]}},
        "actuators": {"candidates": [1, 2, 3], "count": 1},
        "control": {"dt": dt, "q": 1, "r": 0.01},
        "simulation": {"horizon": 10.0, "initial_state": [0.001, 0, 0, 0]},
        "criterion": "sum_abs_displacement",
        "criteria": ["lqg_cost", "quadratic_cost"],
        "search": {"strategy": "exhaustive"},
        "sensors": {"collocated": "displacement"},
        "estimator": {"process_noise": {"force_std": 0.1, "at": "all"},
                      "measurement_noise_std": 1e-3},
    }
    bw = np.vstack([np.zeros((2, 2)), minv])
    _, gamma_d = zoh_input(g, bw, dt)
    w = 0.01 * gamma_d @ gamma_d.T
    q, r = np.eye(4), 0.01 * np.eye(1)
    x0 = np.array([0.001, 0, 0, 0])
    out = []
    for loc in (1, 2, 3):
        f = pattern(loc)
        h = np.concatenate([np.zeros(2), minv @ f])[:, None]
        a, b = beams.zoh(g, h, dt)
        p, k, khist = refined_dlqr(a, b, q, r)
        c_s = np.concatenate([f, np.zeros(2)])[None, :]
        v = 1e-6 * np.eye(1)
        pe, ell, hist = refined_dual_dare(a, c_s, w, v)
        j = lqg(a, b, k, c_s, ell, w, v, q, r, np.hstack([np.eye(2), np.zeros((2, 2))]), x0, 10000)
        out.append({"locations": [loc], "a": mat(a), "c": mat(c_s), "w": mat(w), "v": mat(v),
                    "p_e": mat(pe), "l": mat(ell), "k": mat(k), "newton_residuals": hist,
                    "lqr_newton_residuals": khist, "j": j})
    return {"name": "paper chain, collocated elongation", "config": cfg, "placements": out}


def main():
    cases = [
        chain_case(),
        beam_case("cantilever, collocated patch displacement",
                  {"collocated": "displacement"}, 0.1, 1e-8, [[1], [7], [3, 15]], [1, 3, 7, 15], 2),
        beam_case("cantilever, tip and midspan velocity",
                  {"dofs": [20, 10], "kind": "velocity"}, 0.1, 1e-4, [[1], [7], [20]], [1, 7, 20], 1),
    ]
    # A two-location placement in a count-2 study needs count = 2; the
    # collocated case lists its single placements as partial ones.
    fixture = {
        "generator": {"script": "scripts/reference/lqg.py", "python": platform.python_version(),
                      "numpy": np.__version__, "scipy": scipy.__version__, "mpmath": mp.__version__,
                      "reference": "SciPy solve_discrete_are on the dual, refined by Newton steps "
                                   "with the residual in mpmath (40 digits)"},
        "cases": cases,
    }
    path = ROOT / "tests" / "fixtures" / "lqg.json"
    path.write_text(json.dumps(fixture, indent=1) + "\n")
    for c in cases:
        for p in c["placements"]:
            print(c["name"], p["locations"], "newton", ["%.1e" % h for h in p["newton_residuals"]],
                  "rho_e %.6f" % p["j"]["estimator_spectral_radius"])


if __name__ == "__main__":
    main()
