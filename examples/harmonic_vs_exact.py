"""The harmonic chain (r = 1) against its exact normal-mode solution.

Run: python examples/harmonic_vs_exact.py
"""

import numpy as np

import granchain as gc
from granchain.analysis import harmonic_chain_displacements

chain = gc.Chain(n=200, traction_ratio=1.0)
times = [2e-4, 1e-3]
res = gc.simulate(chain, t_end=1e-3, integrator="gear5", snapshots=times)
exact = harmonic_chain_displacements(chain.n, chain.stiffness, chain.mass, chain.delta0, times)
err = np.abs(res.data.u.values - exact).max() / chain.delta0
print(f"largest deviation from the exact solution: {err:.2e} delta0")
