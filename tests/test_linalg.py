"""control_common.linalg: the compiled 3x3 helpers of the controllers' per-tick maps."""
import numpy as np
import pytest

from control_common import linalg
from control_common.linalg import damped_inverse_3x3, min_eigenvalue_sym3


def test_compiled_damped_inverse_equals_the_svd_formula():
    """The compiled DLS inverse (adjugate when every σ ≥ 1.02 σ_min, SVD otherwise) against
    the SVD formula in numpy, on random and near-singular 3x3 matrices: round-off (1e-12
    relative to the largest entry)."""
    def reference(A, sm, dm):
        U, s, Vt = np.linalg.svd(A)
        lam2 = np.where(s < sm, dm**2 * (1.0 - (s / sm) ** 2), 0.0)
        return (Vt.T * (s / (s * s + lam2))) @ U.T
    rng = np.random.default_rng(7)
    for k in range(3000):
        A = rng.normal(size=(3, 3)) * rng.uniform(0.1, 30.0)
        if k % 3 == 0:       # nearly dependent columns: the filtered branch
            A[:, 2] = A[:, 0] * rng.uniform(-1.0, 1.0) + 1e-3 * rng.normal(size=3)
        r = reference(A, 1.0, 1.0)
        np.testing.assert_allclose(damped_inverse_3x3(A, 1.0, 1.0), r, atol=1e-12 * max(1.0, np.abs(r).max()))


def test_min_eigenvalue_of_symmetric_3x3_matches_numpy():
    """Closed form against LAPACK: within ~sqrt(eps) of the largest entry (acos is
    ill-conditioned near ±1, i.e. for nearly repeated eigenvalues), which the 2 % margin of
    damped_inverse_3x3's branch test absorbs."""
    rng = np.random.default_rng(11)
    for k in range(2000):
        A = rng.normal(size=(3, 3)) * rng.uniform(0.1, 30.0)
        if k % 4 == 0:       # rank-deficient AᵀA: smallest eigenvalue ~ 0
            A[:, 2] = A[:, 0] + 1e-9 * rng.normal(size=3)
        M = A.T @ A
        want = np.linalg.eigvalsh(M)[0]
        assert min_eigenvalue_sym3(M) == pytest.approx(want, abs=1e-7 * np.abs(M).max())
    assert min_eigenvalue_sym3(4.0 * np.eye(3)) == 4.0       # p2 = 0: the scalar branch


def test_warm_up_compiles_what_the_controllers_call():
    linalg.warm_up()
    if not hasattr(damped_inverse_3x3, "signatures"):
        pytest.skip("NUMBA_DISABLE_JIT")
    assert damped_inverse_3x3.signatures and min_eigenvalue_sym3.signatures
