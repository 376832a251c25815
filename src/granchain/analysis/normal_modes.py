"""The harmonic chain (r = 1) solved exactly by normal modes (the paper's eq. 9-11).

With bead 0 held at delta0 and beads 1..N-1 free to move (right end free), write
u_n = delta0 + w_n: w obeys m w'' = -K w with w_0 = 0, w_n(0) = -delta0, w_n'(0) = 0, where
K is the fixed-free stiffness matrix of the N-1 moving beads. Its modes are

    omega_l^2 = 4 k/m cos^2(l pi / (2N-1)),   l = 1..N-1                        (eq. 10)
    u_n(t) = delta0 + (-1)^n sum_l C_l sin(2 n l pi / (2N-1)) cos(omega_l t)     (eq. 11)

and the initial condition fixes C_l by the discrete orthogonality
sum_{n=1}^{N-1} sin(2nl pi/(2N-1)) sin(2nl' pi/(2N-1)) = (2N-1)/4 delta_{ll'}:

    C_l = -(4 delta0 / (2N-1)) sum_{n=1}^{N-1} (-1)^n sin(2 n l pi / (2N-1)).
"""

from __future__ import annotations

import numpy as np


def harmonic_chain_frequencies(n: int, stiffness: float, mass: float) -> np.ndarray:
    """The normal-mode frequencies of the harmonic chain with bead 0 held (eq. 10).

    Args:
        n: the number of beads N.
        stiffness: the springs' k [N/m].
        mass: the beads' m [kg].

    Returns:
        omega_l for l = 1..N-1 [rad/s], shape [N-1].
    """
    mode = np.arange(1, n)
    return 2.0 * np.sqrt(stiffness / mass) * np.abs(np.cos(mode * np.pi / (2 * n - 1)))


def harmonic_chain_modes(n: int) -> np.ndarray:
    """The normal-mode shapes of the harmonic chain with bead 0 held.

    Args:
        n: the number of beads N.

    Returns:
        (-1)^i sin(2 i l pi / (2N - 1)), shape [N-1 modes l, N beads i] (zero at the
        held bead 0).
    """
    i = np.arange(n)
    mode = np.arange(1, n)[:, None]
    return (-1.0) ** i * np.sin(2.0 * i * mode * np.pi / (2 * n - 1))


def harmonic_chain_coefficients(n: int, delta0: float) -> np.ndarray:
    """The modal coefficients of the paper's shock in the harmonic chain.

    Args:
        n: the number of beads N.
        delta0: the wall's displacement [m]: u_0 = delta0, u_{i>0}(0) = 0, v(0) = 0.

    Returns:
        C_l [m] for l = 1..N-1, shape [N-1].
    """
    modes = harmonic_chain_modes(n)[:, 1:]
    return -(4.0 * delta0 / (2 * n - 1)) * modes.sum(axis=1)


def harmonic_chain_displacements(n: int, stiffness: float, mass: float, delta0: float,
                                 t) -> np.ndarray:
    """Exact u_i(t) [m] of the harmonic chain, shape [len(t), N] (or [N] for scalar t).

    Args:
        n: number of beads N (bead 0 held at delta0, right end free).
        stiffness: spring constant k [N/m].
        mass: bead mass m [kg].
        delta0: the wall's displacement [m].
        t: time or times [s].
    """
    t_arr = np.atleast_1d(np.asarray(t, dtype=np.float64))
    omega = harmonic_chain_frequencies(n, stiffness, mass)
    coeff = harmonic_chain_coefficients(n, delta0)
    modes = harmonic_chain_modes(n)
    u = delta0 + (np.cos(np.outer(t_arr, omega)) * coeff) @ modes
    u[:, 0] = delta0
    return u[0] if np.ndim(t) == 0 else u
