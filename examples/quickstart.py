"""A first look: simulate a short no-tension chain, fit the decay of the front, save.

Run: python examples/quickstart.py          (SMOKE=1 for a smaller chain, as in the tests)
"""

import os

import granchain as gc
from granchain import analysis

smoke = os.environ.get("SMOKE") == "1"
chain = gc.Chain(n=300 if smoke else 1500)
t_end = 2e-3 if smoke else 1.4e-2
res = gc.simulate(chain, t_end=t_end, snapshots=[t_end], progress=not smoke)

fit = analysis.amplitude_decay(res)
width = analysis.width_growth(res)
print(f"c_s = {chain.sound_speed:.2f} m/s; front speed "
      f"{analysis.front_speed_fit(res)[0]:.2f} m/s")
print(f"A ~ t^-{-fit.exponent:.4f} (+- {fit.stderr:.1e}), L ~ t^{width.exponent:.4f} "
      f"over [{fit.t_min:.3g}, {fit.t_max:.3g}] s")
print(f"max relative energy error {float(res.data.energy_error.max()):.2e}")
res.save("quickstart.nc")
