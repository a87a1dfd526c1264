#!/usr/bin/env python3
"""Reference for robust studies: tests/fixtures/robust.json, checked by
tests/reference_robust.rs.

Reads the results.json quell wrote for each case (QUELL_ROBUST_RESULTS=DIR
cargo test --test reference_robust), and recomputes every placement's
robust statistics in numpy from the study's own `uncertainty.drawn` and
gains, on plants written independently here (the beam of beams.py; the
chain assembled below), as the issue defines a sample: ωᵢ·frequency_scaleᵢ,
ζᵢ = damping_ratioᵢ, column ℓ of the modal input times
actuator_gain_scaleₗ; a chain's masses, element stiffnesses and dampings
times their scales. Per sample: ZOH (expm), the nominal K (and L, with the
filter's nominal model) on the sample plant, ρ ≥ 1 unstable, else
J = Σₖ Σᵢ |yᵢ(k)| over N samples from x(0) (x̂(0) = 0). Statistics: mean
and numpy.quantile(·, 0.9) over the stable samples, worst = max when all
are stable (else null), stable_fraction.

Run: python scripts/reference/robust.py DIR
"""

from __future__ import annotations

import json
import platform
import sys
from pathlib import Path

import numpy as np
import scipy
import scipy.linalg as sl

sys.path.insert(0, str(Path(__file__).resolve().parent))
import beams  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]


def chain_matrices(masses, stiffness, damping):
    n = len(masses)

    def assemble(e):
        out = np.zeros((n, n))
        for i, v in enumerate(e):  # element i joins mass i−1 and mass i
            if i - 1 >= 0:
                out[i - 1, i - 1] += v
            if i < n:
                out[i, i] += v
            if i - 1 >= 0 and i < n:
                out[i - 1, i] -= v
                out[i, i - 1] -= v
        return out

    return np.diag(masses), assemble(damping), assemble(stiffness)


def chain_pattern(n, e):
    f = np.zeros(n)
    if e <= n:
        f[e - 1] += 1.0
    if e >= 2:
        f[e - 2] -= 1.0
    return f


def second_order(m, c, k, f):
    n = m.shape[0]
    minv = np.linalg.inv(m)
    g = np.block([[np.zeros((n, n)), np.eye(n)], [-minv @ k, -minv @ c]])
    h = np.vstack([np.zeros((n, f.shape[1])), minv @ f])
    return g, h


def modal(omega, zeta, phi_t_f):
    r = len(omega)
    g = np.block([[np.zeros((r, r)), np.eye(r)], [-np.diag(omega**2), -np.diag(2 * zeta * omega)]])
    h = np.vstack([np.zeros((r, phi_t_f.shape[1])), phi_t_f])
    return g, h


def transient(phi, c, z0, samples):
    z = np.array(z0, dtype=float)
    total = 0.0
    for _ in range(samples):
        total += float(np.abs(c @ z).sum())
        z = phi @ z
    return total


def stats(nominal, js):
    stable = sorted(j for j in js if j is not None)
    return {
        "nominal": nominal,
        "mean": float(np.mean(stable)) if stable else None,
        "worst": float(max(stable)) if stable and len(stable) == len(js) else None,
        "quantile_90": float(np.quantile(stable, 0.9)) if stable else None,
        "stable_fraction": len(stable) / len(js),
        "samples": js,
    }


def ranked(st, robust):
    if robust == "mean":
        return st["mean"]
    if robust == "worst":
        return st["worst"]
    stable = sorted(j for j in st["samples"] if j is not None)
    return float(np.quantile(stable, robust["quantile"])) if stable else None


def case(results):
    cfg = results["config"]
    dt = cfg["control"]["dt"]
    samples = results["samples"]
    drawn = results["uncertainty"]["drawn"]
    x0 = np.array(results["initial_state"])
    plant = cfg["plant"]
    out = []
    if "beam" in plant:
        model = beams.ModalBeam(plant["beam"])
        r = model.r
        c_out = model.c()

        def system(locs, d):
            f = model.phi.T @ np.column_stack([model.fe.patch_load(e) for e in locs])
            if d is None:
                return modal(model.omega, model.zeta, f)
            f = f * np.array([d["actuator_gain_scale"][e - 1] for e in locs])[None, :]
            return modal(model.omega * np.array(d["frequency_scale"]), np.array(d["damping_ratio"]), f)

        def sensors(locs):
            return None
    else:
        ch = plant["chain"]
        n = len(ch["masses"])
        c_out = np.hstack([np.eye(n), np.zeros((n, n))])

        def system(locs, d):
            s = d or {"mass_scale": [1] * n, "stiffness_scale": [1] * (n + 1), "damping_scale": [1] * (n + 1)}
            m, c, k = chain_matrices(np.array(ch["masses"]) * s["mass_scale"],
                                     np.array(ch["stiffness"]) * s["stiffness_scale"],
                                     np.array(ch["damping"]) * s["damping_scale"])
            f = np.column_stack([chain_pattern(n, e) for e in locs])
            return second_order(m, c, k, f)

        def sensors(locs):
            f = np.column_stack([chain_pattern(n, e) for e in locs]).T
            return np.hstack([f, np.zeros_like(f)])

    for e in results["evaluated"]:
        locs = e["locations"]
        k = np.array(e["gain"])
        a, b = beams.zoh(*system(locs, None), dt)
        ell = np.array(e["filter_gain"]) if e.get("filter_gain") else None
        cs = sensors(locs)
        nx = a.shape[0]

        def loop(a_s, b_s):
            if ell is None:
                return a_s - b_s @ k, c_out, x0
            phi = np.block([[a_s, -b_s @ k], [ell @ cs, a - b @ k - ell @ cs]])
            return phi, np.hstack([c_out, np.zeros_like(c_out)]), np.concatenate([x0, np.zeros(nx)])

        phi, c, z0 = loop(a, b)
        nominal = transient(phi, c, z0, samples)
        js = []
        for d in drawn:
            a_s, b_s = beams.zoh(*system(locs, d), dt)
            phi, c, z0 = loop(a_s, b_s)
            if np.max(np.abs(np.linalg.eigvals(phi))) >= 1.0:
                js.append(None)
            else:
                js.append(transient(phi, c, z0, samples))
        st = stats(nominal, js)
        st["ranked"] = ranked(st, cfg["robust"])
        st["locations"] = locs
        del st["samples"]
        out.append(st)
    return {"drawn": drawn, "placements": out}


def main():
    src = Path(sys.argv[1])
    cases = {p.stem: case(json.loads(p.read_text())) for p in sorted(src.glob("*.json"))}
    fixture = {
        "generator": {"script": "scripts/reference/robust.py", "python": platform.python_version(),
                      "numpy": np.__version__, "scipy": scipy.__version__},
        "cases": cases,
    }
    (ROOT / "tests" / "fixtures" / "robust.json").write_text(json.dumps(fixture, indent=1) + "\n")
    for name, c in cases.items():
        for p in c["placements"]:
            print(name, p["locations"], p["ranked"], p["stable_fraction"])


if __name__ == "__main__":
    main()
