"""zoh, dlqr and dare against SciPy (the reference) and python-control's conventions."""

import numpy as np
import pytest
import scipy.linalg
import scipy.signal

import control
import quell


def rel(x, ref):
    return np.linalg.norm(np.asarray(x) - ref) / np.linalg.norm(ref)


def scipy_lqr(a, b, q, r):
    """SciPy's X and the gain K = (R + BᵀXB)⁻¹ BᵀXA."""
    x = scipy.linalg.solve_discrete_are(a, b, q, r)
    k = scipy.linalg.solve(r + b.T @ x @ b, b.T @ x @ a)
    return x, k


def random_systems():
    """Seeded random (A, B, Q, R): A with eigenvalues inside and outside the
    unit circle, random B (stabilisable with probability one), Q ⪰ 0, R ≻ 0."""
    rng = np.random.default_rng(20261224)
    out = []
    for n, m in [(2, 1), (3, 1), (4, 1), (4, 2), (6, 2), (8, 3), (12, 2)]:
        for _ in range(4):
            a = rng.standard_normal((n, n))
            a *= 1.2 / max(abs(np.linalg.eigvals(a)))
            b = rng.standard_normal((n, m))
            g = rng.standard_normal((n, n))
            q = g @ g.T / n + 1e-3 * np.eye(n)
            h = rng.standard_normal((m, m))
            r = h @ h.T + 0.1 * np.eye(m)
            out.append((a, b, q, r))
    return out


def chain(n, k=1000.0, c=0.05, mass=1.0):
    """A lightly damped chain of n equal masses between two walls, a force on each mass."""
    kk = np.zeros((n, n))
    cc = np.zeros((n, n))
    for i in range(n + 1):
        for mat, v in ((kk, k), (cc, c)):
            if i > 0:
                mat[i - 1, i - 1] += v
            if i < n:
                mat[i, i] += v
            if 0 < i < n:
                mat[i - 1, i] -= v
                mat[i, i - 1] -= v
    minv = np.eye(n) / mass
    a = np.block([[np.zeros((n, n)), np.eye(n)], [-minv @ kk, -minv @ cc]])
    b = np.vstack([np.zeros((n, n)), minv])
    return a, b


def scipy_zoh(a, b, dt):
    n, m = b.shape
    aug = np.zeros((n + m, n + m))
    aug[:n, :n] = a
    aug[:n, n:] = b
    e = scipy.linalg.expm(aug * dt)
    return e[:n, :n], e[:n, n:]


@pytest.mark.parametrize("case", range(len(random_systems())))
def test_dare_and_dlqr_match_scipy_on_random_systems(case):
    a, b, q, r = random_systems()[case]
    x_ref, k_ref = scipy_lqr(a, b, q, r)
    x = quell.dare(a, b, q, r)
    assert rel(x, x_ref) < 1e-9
    k, s, e = quell.dlqr(a, b, q, r)
    assert rel(k, k_ref) < 1e-9
    assert rel(s, x_ref) < 1e-9
    e_ref = np.linalg.eigvals(a - b @ k_ref)
    assert e.dtype == np.complex128 and e.shape == (a.shape[0],)
    assert np.allclose(np.sort_complex(e), np.sort_complex(e_ref), rtol=0, atol=1e-9)


@pytest.mark.parametrize("n", [2, 4, 8, 12])
def test_lightly_damped_chains_match_scipy(n):
    a_c, b_c = chain(n)
    dt = 1e-3
    a, b = quell.zoh(a_c, b_c[:, :1], dt)
    a_ref, b_ref = scipy_zoh(a_c, b_c[:, :1], dt)
    assert rel(a, a_ref) < 1e-12 and rel(b, b_ref) < 1e-12
    q, r = np.eye(2 * n), np.array([[0.01]])
    x_ref, k_ref = scipy_lqr(a_ref, b_ref, q, r)
    assert rel(quell.dare(a_ref, b_ref, q, r), x_ref) < 1e-9
    k, s, e = quell.dlqr(a_ref, b_ref, q, r)
    assert rel(k, k_ref) < 1e-9 and rel(s, x_ref) < 1e-9
    # E is the certificate's eigenvalues of A − BK (quell's QR up to 32
    # states): each within 1e-9 of one of NumPy's for SciPy's gain, one to one.
    e_ref = list(np.linalg.eigvals(a_ref - b_ref @ k_ref))
    assert e.dtype == np.complex128 and e.shape == (2 * n,)
    for z in e:
        nearest = min(range(len(e_ref)), key=lambda i: abs(e_ref[i] - z))
        assert abs(e_ref[nearest] - z) < 1e-9, (z, e_ref[nearest])
        e_ref.pop(nearest)


def test_python_control_conventions():
    """The same return values as python-control: c2d's (A, B) and dlqr's (K, S, E)."""
    a_c, b_c = chain(2, k=500.0, c=0.3)
    sys = control.c2d(control.ss(a_c, b_c[:, :1], np.eye(4), 0), 1e-3, "zoh")
    a, b = quell.zoh(a_c, b_c[:, :1], 1e-3)
    assert rel(a, sys.A) < 1e-12 and rel(b, sys.B) < 1e-12
    q, r = np.eye(4), 0.01
    k_ref, s_ref, e_ref = control.dlqr(sys.A, sys.B, q, r)
    k, s, e = quell.dlqr(sys.A, sys.B, q, r)
    assert k.shape == k_ref.shape and s.shape == s_ref.shape and e.shape == e_ref.shape
    # python-control is a looser reference (see the issue): 1e-6.
    assert rel(k, k_ref) < 1e-6 and rel(s, s_ref) < 1e-6
    assert np.allclose(np.sort_complex(e), np.sort_complex(e_ref), atol=1e-6)


def test_lists_and_integers_are_arrays():
    k, _, _ = quell.dlqr([[1, 1], [0, 1]], [[0], [1]], [[1, 0], [0, 1]], [[1]])
    x_ref, k_ref = scipy_lqr(np.array([[1.0, 1], [0, 1]]), np.array([[0.0], [1]]), np.eye(2), np.eye(1))
    assert rel(k, k_ref) < 1e-9


def test_bad_arrays_name_the_argument():
    a, b = np.eye(2) * 0.5, np.ones((2, 1))
    q, r = np.eye(2), np.eye(1)
    bad = a.copy()
    bad[1, 0] = np.nan
    with pytest.raises(ValueError, match=r"^a: entry \(1, 0\) is not finite"):
        quell.dlqr(bad, b, q, r)
    with pytest.raises(ValueError, match=r"^b: must be 2×any, got 3×1"):
        quell.dlqr(a, np.ones((3, 1)), q, r)
    with pytest.raises(ValueError, match=r"^a: must be 2×2, got 2×3"):
        quell.dare(np.ones((2, 3)), b, q, r)
    with pytest.raises(ValueError, match=r"^r: must be 1×1, got 2×2"):
        quell.dare(a, b, q, np.eye(2))
    with pytest.raises(ValueError, match=r"^q: must be a 2-D array"):
        quell.dare(a, b, np.ones((2, 2, 2)), r)
    with pytest.raises(ValueError, match=r"^r: .*positive definite"):
        quell.dlqr(a, b, q, -np.eye(1))
    with pytest.raises(ValueError, match=r"^dt: must be finite and > 0"):
        quell.zoh(a, b, float("inf"))
    with pytest.raises(ValueError, match=r"^b: entry \(0, 0\) is not finite"):
        quell.zoh(a, np.full((2, 1), np.inf), 0.1)


def test_a_system_that_cannot_be_stabilised_raises():
    # The unstable mode 2 is not reached by B.
    a = np.diag([2.0, 0.5])
    b = np.array([[0.0], [1.0]])
    # The Hautus test names the unreached eigenvalue and its state.
    with pytest.raises(
        quell.RiccatiError,
        match=r"not stabilisable: the eigenvalue λ = 2\.000000000 of A .* carried by state 1 \(1-based\)",
    ):
        quell.dlqr(a, b, np.eye(2), np.eye(1))
    with pytest.raises(quell.QuellError):
        quell.dare(a, b, np.eye(2), np.eye(1))
