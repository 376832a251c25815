"""The closed-form normal-mode solution of the harmonic chain against a direct
eigen-decomposition of its stiffness matrix."""

import numpy as np
import pytest
from scipy.linalg import eigh

from granchain.analysis import harmonic_chain_displacements, harmonic_chain_frequencies


def eigen_solution(n, k, m, delta0, t):
    # beads 1..N-1 move; bead 0 fixed at delta0; right end free
    size = n - 1
    K = np.zeros((size, size))
    for j in range(size):
        K[j, j] = 2 * k if j < size - 1 else k
        if j + 1 < size:
            K[j, j + 1] = K[j + 1, j] = -k
    w2, phi = eigh(K / m)
    w0 = -delta0 * np.ones(size)
    coeff = phi.T @ w0
    u = delta0 + (np.cos(np.outer(t, np.sqrt(w2))) * coeff) @ phi.T
    return np.hstack([np.full((len(t), 1), delta0), u]), np.sqrt(w2)


@pytest.mark.parametrize("n", [2, 3, 10, 57, 300])
def test_closed_form_matches_eigendecomposition(n):
    k, m, delta0 = 1e7, 9.948e-4, 5e-4
    t = np.array([0.0, 3.3e-6, 1e-4, 7.7e-4])
    exact, omega = eigen_solution(n, k, m, delta0, t)
    # eigh's eigenvalues are accurate to ~eps * ||K/m|| in absolute terms
    w2 = np.sort(harmonic_chain_frequencies(n, k, m)) ** 2
    np.testing.assert_allclose(w2, omega**2, rtol=1e-13, atol=50 * np.finfo(float).eps * w2.max())
    u = harmonic_chain_displacements(n, k, m, delta0, t)
    assert np.abs(u - exact).max() < 1e-12 * delta0
    # u_i(0) = 0 for i > 0: a cancelling sum of N terms ~delta0, rounding ~N eps delta0
    np.testing.assert_allclose(u[0, 1:], 0.0, atol=4 * n * np.finfo(float).eps * delta0)
