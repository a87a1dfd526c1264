#!/usr/bin/env python3
"""Writes the square-membrane FE model of docs/examples/membrane-fe-model.json.

    python3 docs/examples/membrane/generate.py

Standard library only. A square membrane of side SIDE (m) under tension
TENSION (N/m), areal density DENSITY (kg/m^2), edges fixed, meshed with
ELEMENTS x ELEMENTS bilinear elements on a uniform grid. With the 1-D
linear-element matrices on the interior nodes (h = SIDE / ELEMENTS)

    K1 = (1/h) tridiag(-1, 2, -1),   M1 = (h/6) tridiag(1, 4, 1),

the bilinear element's matrices assemble to the Kronecker products

    K = TENSION (K1 (x) M1 + M1 (x) K1),   M = DENSITY (M1 (x) M1),

so the eigenvalues are (TENSION / DENSITY)(mu_i + mu_j), mu_k those of
(K1, M1): every mode (i, j) with i != j has the same frequency as (j, i)
(the square's double eigenvalues). The 8 lowest modes are (1,1), the pairs
(1,2)/(2,1), (2,2), (1,3)/(3,1), (2,3)/(3,2): 8 modes end after a pair, so
the truncation splits none.

Interior node (i, j), i, j = 1 ... ELEMENTS-1, at x = i h, y = j h, is DOF
(j - 1)(ELEMENTS - 1) + i (1-based), its transverse displacement (m).

Writes, next to this script: M.mtx and K.mtx (coordinate real symmetric,
lower triangle), F.mtx (array real general: column l is a unit point force
at actuator location l), and ../membrane-fe-model.json, the study.
"""

import json
import os
import re

SIDE = 0.5  # m
ELEMENTS = 26  # per side: 25 x 25 = 625 interior nodes (free DOFs)
TENSION = 500.0  # N/m
DENSITY = 0.5  # kg/m^2

N = ELEMENTS - 1
H = SIDE / ELEMENTS
CENTRE = (N + 1) // 2  # node 13 of 25 sits at x = SIDE / 2

# Candidate point-force actuators, (i, j) grid nodes: the centre, then
# pairs that a symmetry of the square maps onto each other (so their
# placements tie), then one off-symmetry point.
ACTUATORS = [
    (CENTRE, CENTRE),
    (7, 7),
    (19, 19),  # 2 mirrored through the centre
    (7, 19),
    (19, 7),  # 4 mirrored in the diagonal
    (CENTRE, 7),
    (7, CENTRE),  # 6 mirrored in the diagonal
    (4, 16),
]
# Nodes whose displacements the criterion sums (and the report plots).
OUTPUTS = [(CENTRE, CENTRE), (7, 7), (19, 19), (7, 19), (19, 7), (10, 16)]
# The initial state: the membrane at rest under a point force here.
LOAD_NODE, LOAD_FORCE = (10, 16), 2.0  # N

MODES = 8
DAMPING_RATIO = 0.02


def dof(i, j):
    """1-based DOF of interior node (i, j)."""
    return (j - 1) * N + i


def tridiagonal(diagonal, off):
    """The 1-D matrix as {(a, b): value} over 1-based interior nodes, a >= b."""
    entries = {}
    for a in range(1, N + 1):
        entries[(a, a)] = diagonal
        if a > 1:
            entries[(a, a - 1)] = off
    return entries


def full(lower):
    """Both triangles of a symmetric {(a, b): v} given by its lower one."""
    out = dict(lower)
    out.update({(b, a): v for (a, b), v in lower.items()})
    return out


K1 = full(tridiagonal(2.0 / H, -1.0 / H))
M1 = full(tridiagonal(4.0 * H / 6.0, H / 6.0))


def kron_entries(terms):
    """Lower triangle of sum_t scale_t (A_t (x) B_t) in DOF numbering, where
    the first factor acts on j (rows of the grid) and the second on i."""
    by_row = {}
    for a in range(1, N + 1):
        by_row[a] = [b for b in range(1, N + 1) if (a, b) in K1]
    entries = {}
    for j in range(1, N + 1):
        for i in range(1, N + 1):
            p = dof(i, j)
            for l in by_row[j]:
                for k in by_row[i]:
                    q = dof(k, l)
                    if q > p:
                        continue
                    v = sum(s * A[(j, l)] * B[(i, k)] for s, A, B in terms)
                    entries[(p, q)] = v
    return entries


def write_symmetric(path, entries):
    items = sorted(entries.items(), key=lambda e: (e[0][1], e[0][0]))
    with open(path, "w", encoding="utf-8", newline="\n") as f:
        f.write("%%MatrixMarket matrix coordinate real symmetric\n")
        f.write("% square membrane, written by docs/examples/membrane/generate.py\n")
        f.write(f"{N * N} {N * N} {len(items)}\n")
        for (p, q), v in items:
            f.write(f"{p} {q} {v!r}\n")


def write_array(path, columns):
    with open(path, "w", encoding="utf-8", newline="\n") as f:
        f.write("%%MatrixMarket matrix array real general\n")
        f.write("% unit point forces, written by docs/examples/membrane/generate.py\n")
        f.write(f"{N * N} {len(columns)}\n")
        for c in columns:
            for r in range(1, N * N + 1):
                f.write("1\n" if r == c else "0\n")


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    stiffness = kron_entries([(TENSION, K1, M1), (TENSION, M1, K1)])
    mass = kron_entries([(DENSITY, M1, M1)])
    write_symmetric(os.path.join(here, "K.mtx"), stiffness)
    write_symmetric(os.path.join(here, "M.mtx"), mass)
    write_array(os.path.join(here, "F.mtx"), [dof(i, j) for i, j in ACTUATORS])
    study = {
        "plant": {
            "fe_model": {
                "mass": "membrane/M.mtx",
                "stiffness": "membrane/K.mtx",
                "influence": "membrane/F.mtx",
                "damping_ratio": DAMPING_RATIO,
                "modes": MODES,
                "displacement_dofs": [dof(i, j) for i, j in OUTPUTS],
            }
        },
        "actuators": {"candidates": list(range(1, len(ACTUATORS) + 1)), "count": 2},
        "control": {"dt": 0.0005, "q": "energy", "r": 0.001},
        "simulation": {
            "horizon": 0.5,
            "initial_state": {"static_load": {"node": dof(*LOAD_NODE), "force": LOAD_FORCE}},
        },
        "criterion": "sum_abs_displacement",
        "search": {"strategy": "exhaustive"},
    }
    with open(os.path.join(here, "..", "membrane-fe-model.json"), "w", encoding="utf-8", newline="\n") as f:
        text = json.dumps(study, indent=2)
        # Lists of numbers on one line, as in the other examples.
        numbers = re.compile(r"\[([-0-9.,\s]+)\]")
        text = numbers.sub(lambda m: "[" + ", ".join(t.strip(",") for t in m.group(1).split()) + "]", text)
        f.write(text + "\n")


if __name__ == "__main__":
    main()
