"""The paper's study from Python (Singhal, Sharma & Mangal): Table 1, and
the gain at location 3 checked against python-control's dlqr.

    python docs/examples/python/paper.py

Needs the quell package (pip install ./crates/python) and python-control.
"""

import pathlib

import numpy as np

import control
import quell

PAPER = pathlib.Path(__file__).resolve().parents[1] / "paper.json"

results = quell.run_study(PAPER)
best = results["best"]
print("placement  J     J/J_best  gain K (u = -Kx)")
for e in sorted(results["evaluated"], key=lambda e: e["locations"]):
    gain = ", ".join(f"{k:.4f}" for k in e["gain"][0])
    print(f"{e['locations'][0]:<10} {e['cost']:.2f}  {e['cost'] / best['cost']:.2f}      [{gain}]")
print(f"best: location {best['locations'][0]} (J = {best['cost']:.6f})")

# One placement by hand: the study's discrete model, python-control's dlqr.
study = quell.Study(PAPER)
d = study.design([3])
k_control, _, _ = control.dlqr(d.a, d.b, np.eye(4), 0.01)
k_quell, _, _ = quell.dlqr(d.a, d.b, np.eye(4), 0.01)
difference = np.abs(d.k - k_control).max() / np.abs(k_control).max()
print(f"K at location 3: quell {np.round(d.k[0], 4)}, python-control {np.round(k_control[0], 4)}")
print(f"largest relative difference {difference:.1e}")
assert difference < 1e-6, difference
assert np.allclose(k_quell, d.k, rtol=1e-12, atol=0)
