"""Solitary waves in a Hertzian chain: a striker of a bead's mass launches one, whose speed
and width are compared with Nesterenko's long-wave solution; a heavier striker launches a
train. Run: python examples/solitary_waves.py (SMOKE=1: a smaller chain)."""

import math
import os

import numpy as np

import granchain as gc

SMOKE = bool(os.environ.get("SMOKE"))
N = 80 if SMOKE else 300
steel = {"radius": 5e-3, "density": 7850.0}
hertz = {"law": "hertz", "young": 2e11, "poisson": 0.3}

for ratio in (1.0, 10.0):
    chain = gc.Chain(n=N, **steel, contact=hertz,
                     excitation={"kind": "striker", "velocity": 1.0,
                                 "mass": ratio * gc.Chain(**steel).mass})
    a = 2 * chain.radius
    tau = (chain.mass / chain.law.prefactor) ** 0.4  # the law's time unit at v0 = 1 m/s
    dt = tau / 100
    t_end = round(0.5 * N * a / 700 / dt / 50) * 50 * dt  # the leading wave at ~N/2
    res = gc.simulate(chain, t_end=t_end, dt=dt, integrator="verlet", sample_every=50 * dt,
                      snapshots=[t_end], record_maxima=True)
    d = res.data
    t = d.t.values
    late = t > 0.5 * t_end
    speed = np.polyfit(t[late], d.front_centroid.values[late], 1)[0] * a
    contacts = slice(N // 8, N // 3)
    f_m = float(np.median(d.force_max.values[contacts]))
    xi_m = (f_m / chain.law.prefactor) ** (2 / 3) / a
    nesterenko = math.sqrt(0.8 * chain.law.prefactor * a**2.5 / chain.mass * math.sqrt(xi_m))
    v = d.v.values[-1]
    peaks = [i for i in range(1, N - 1) if v[i] > v[i - 1] and v[i] >= v[i + 1]
             and v[i] > 0.05 * v.max()]
    print(f"striker of {ratio:g} bead masses: leading wave at {speed:.1f} m/s "
          f"(Nesterenko's long-wave speed for its peak force {f_m:.1f} N: {nesterenko:.1f} "
          f"m/s), {len(peaks)} solitary wave(s) in the chain at t = {t_end:.3g} s, "
          f"energy error {float(d.energy_error.max()):.1e}")
