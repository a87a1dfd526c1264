"""High-precision (mpmath) reference for one beam case of beams.json: decides
whether SciPy or quell is nearer the truth where they differ by more than
SciPy's own accuracy.

The same model as beams.py, every step in mpmath at DPS digits, from the
config's binary floats taken exactly:

* K and M assembled in mp; the generalized eigenproblem by the Cholesky
  factor of M and mpmath's symmetric eigensolver (eigsy), mass-normalised and
  signed as in beams.py;
* the ZOH by mpmath's expm of the augmented matrix;
* P by Newton–Hewer iterations in mp started from SciPy's P (each Stein
  equation by Smith's doubling, to ‖Φ^(2^j)‖ < 10^−DPS), until the update is
  below 10^(5−DPS); K and Φ from that P;
* J by the closed-loop recursion in mp over the N samples.

The results are rounded to the nearest double for the fixture.
"""

from __future__ import annotations

import mpmath as mp
import numpy as np

import beams

DPS = 40


def mpm(a) -> mp.matrix:
    a = np.atleast_2d(np.asarray(a, dtype=float))
    return mp.matrix([[mp.mpf(float(v)) for v in row] for row in a])


def to_float(m: mp.matrix) -> list[list[float]]:
    return [[float(m[i, j]) for j in range(m.cols)] for i in range(m.rows)]


def fro(m: mp.matrix):
    return mp.sqrt(mp.fsum(m[i, j] ** 2 for i in range(m.rows) for j in range(m.cols)))


def to_obj(m: mp.matrix) -> np.ndarray:
    return np.array([[m[i, j] for j in range(m.cols)] for i in range(m.rows)], dtype=object)


class MpBeam:
    def __init__(self, beam: dict):
        length = mp.mpf(beam["length"])
        b, t = mp.mpf(beam["width"]), mp.mpf(beam["thickness"])
        e_mod, rho = mp.mpf(beam["youngs_modulus"]), mp.mpf(beam["density"])
        ne = beam["elements"]
        h = length / ne
        ei = e_mod * b * t**3 / 12
        rho_a = rho * b * t
        ke, me = beams.element_matrices(ei, rho_a, h, matrix=mp.matrix)
        held = beams.held_dofs(beam["supports"], ne)
        free = [d for d in range(2 * (ne + 1)) if d not in held]
        index = {d: i for i, d in enumerate(free)}
        n = len(free)
        k = mp.zeros(n, n)
        m = mp.zeros(n, n)
        for e in range(ne):
            for a in range(4):
                for c in range(4):
                    ga, gc = 2 * e + a, 2 * e + c
                    if ga in index and gc in index:
                        k[index[ga], index[gc]] += ke[a, c]
                        m[index[ga], index[gc]] += me[a, c]
        self.k, self.m, self.free, self.index = k, m, free, index
        self.w_nodes = [nd for nd in range(ne + 1) if 2 * nd not in held]
        self.w_rows = [index[2 * nd] for nd in self.w_nodes]
        patch = beam["patch"]
        bp = mp.mpf(patch.get("width", beam["width"]))
        self.ka = mp.mpf(patch["youngs_modulus"]) * mp.mpf(patch["d31"]) * bp * (t + mp.mpf(patch["thickness"])) / 2

        # K φ = λ M φ: L⁻¹ K L⁻ᵀ y = λ y with M = L Lᵀ, φ = L⁻ᵀ y (φᵀMφ = yᵀy = 1).
        ell = mp.cholesky(m)
        linv = mp.inverse(ell)
        s = linv * k * linv.T
        s = (s + s.T) / 2
        lam, y = mp.eigsy(s)
        order = sorted(range(n), key=lambda i: lam[i])
        r = beam["modes"]
        self.r = r
        self.lam = [lam[i] for i in order[:r]]
        phi = mp.zeros(n, r)
        ycols = linv.T * y
        for c, i in enumerate(order[:r]):
            col = [ycols[row, i] for row in range(n)]
            w = [col[row] for row in self.w_rows]
            top = max(abs(v) for v in w)
            j = next(j for j, v in enumerate(w) if abs(v) >= top * (1 - mp.mpf(beams.SIGN_TIE)))
            sign = -1 if w[j] < 0 else 1
            for row in range(n):
                phi[row, c] = sign * col[row]
        self.phi = phi
        self.omega = [mp.sqrt(v) for v in self.lam]
        z = beam["damping_ratio"]
        self.zeta = [mp.mpf(z)] * r if not isinstance(z, list) else [mp.mpf(v) for v in z]

    def frequencies_hz(self):
        return [w / (2 * mp.pi) for w in self.omega]

    def g(self):
        r = self.r
        g = mp.zeros(2 * r, 2 * r)
        for i in range(r):
            g[i, r + i] = 1
            g[r + i, i] = -self.omega[i] ** 2
            g[r + i, r + i] = -2 * self.zeta[i] * self.omega[i]
        return g

    def h(self, locations):
        r, n = self.r, len(self.free)
        h = mp.zeros(2 * r, len(locations))
        for c, e in enumerate(sorted(locations)):
            f = [mp.mpf(0)] * n
            for node, sign in ((e - 1, -1), (e, 1)):
                dof = 2 * node + 1
                if dof in self.index:
                    f[self.index[dof]] += sign * self.ka
            for i in range(r):
                h[r + i, c] = mp.fsum(self.phi[row, i] * f[row] for row in range(n))
        return h

    def c(self):
        r = self.r
        c = mp.zeros(len(self.w_rows), 2 * r)
        for o, row in enumerate(self.w_rows):
            for i in range(r):
                c[o, i] = self.phi[row, i]
        return c

    def energy_q(self):
        r = self.r
        q = mp.zeros(2 * r, 2 * r)
        for i in range(r):
            q[i, i] = self.lam[i]
            q[r + i, r + i] = 1
        return q

    def initial_state(self, spec):
        r = self.r
        x0 = mp.zeros(2 * r, 1)
        if "mode" in spec:
            i = spec["mode"] - 1
            top = max(abs(self.phi[row, i]) for row in self.w_rows)
            x0[i] = mp.mpf(spec["peak_displacement"]) / top
        else:
            load = spec["static_load"]
            f = mp.zeros(len(self.free), 1)
            f[self.index[2 * load["node"]]] = mp.mpf(load["force"])
            ws = mp.lu_solve(self.k, f)
            eta = self.phi.T * (self.m * ws)
            for i in range(r):
                x0[i] = eta[i]
        return x0


def zoh(g, h, dt):
    n, m = g.rows, h.cols
    aug = mp.zeros(n + m, n + m)
    for i in range(n):
        for j in range(n):
            aug[i, j] = g[i, j] * dt
        for j in range(m):
            aug[i, n + j] = h[i, j] * dt
    e = mp.expm(aug)
    return e[0:n, 0:n], e[0:n, n : n + m]


def stein(phi, w):
    """P = Φᵀ P Φ + W by Smith's doubling."""
    s, ak = w.copy(), phi.copy()
    eps = mp.mpf(10) ** (-DPS - 5)
    for _ in range(80):
        s = s + ak.T * s * ak
        ak = ak * ak
        if fro(ak) < eps:
            return s
    raise RuntimeError("Smith doubling did not converge")


def gain(a, b, r, p):
    # R + BᵀPB is 1×1 or 2×2 here.
    return mp.inverse(r + b.T * p * b) * (b.T * p * a)


def dare(a, b, q, r, p0):
    p = p0
    tol = mp.mpf(10) ** (5 - DPS)
    for it in range(30):
        k = gain(a, b, r, p)
        phi = a - b * k
        p_new = stein(phi, q + k.T * r * k)
        p_new = (p_new + p_new.T) / 2
        step = fro(p_new - p) / fro(p_new)
        p = p_new
        if step < tol:
            return p, it + 1
    raise RuntimeError("Newton-Hewer did not converge")


def sums(phi, c, x0, samples):
    phi_o, c_o = to_obj(phi), to_obj(c)
    x = np.array([x0[i] for i in range(x0.rows)], dtype=object)
    s_abs, s_sq = [], []
    for _ in range(samples):
        y = c_o.dot(x)
        s_abs.extend(abs(v) for v in y)
        s_sq.extend(v * v for v in y)
        x = phi_o.dot(x)
    return mp.fsum(s_abs), mp.fsum(s_sq)


def reference(case: dict, placements, states) -> dict:
    """mp values for the given placements (lists of locations) and initial
    state indices of a beams.build_case result."""
    with mp.workdps(DPS):
        cfg = case["config"]
        model = MpBeam(cfg["plant"]["beam"])
        dt = mp.mpf(cfg["control"]["dt"])
        samples = case["samples"]
        count = cfg["actuators"]["count"]
        r = mp.mpf(cfg["control"]["r"]) * mp.eye(count)
        q = model.energy_q()
        g = model.g()
        c = model.c()
        x0s = [model.initial_state(case["initial_states"][i]) for i in states]
        out = []
        for locs in placements:
            scipy_pl = next(pl for pl in case["placements"] if pl["locations"] == locs)
            a, b = zoh(g, model.h(locs), dt)
            p, iterations = dare(a, b, q, r, mpm(scipy_pl["p"]))
            k = gain(a, b, r, p)
            phi = a - b * k
            j = {name: [] for name in beams.CRITERIA}
            for x0 in x0s:
                s_abs, s_sq = sums(phi, c, x0, samples)
                j["sum_abs_displacement"].append(float(s_abs))
                j["sum_squared_displacement"].append(float(s_sq))
                j["quadratic_cost"].append(float((x0.T * p * x0)[0, 0]))
            out.append(
                {
                    "locations": locs,
                    "newton_iterations": iterations,
                    "a": to_float(a),
                    "b": to_float(b),
                    "p": to_float(p),
                    "k": to_float(k),
                    "j": j,
                }
            )
        return {
            "dps": DPS,
            "mpmath": mp.__version__,
            "states": list(states),
            "natural_frequencies_hz": [float(f) for f in model.frequencies_hz()],
            "x0": [[float(x0[i]) for i in range(x0.rows)] for x0 in x0s],
            "placements": out,
        }
