import numpy as np

from .common import new

NAME = "fig_integrator_study"
CAPTION = ("Maximum relative energy error against the time step for each integrator, on the "
           "no-tension chain (r = 0, filled markers, solid) and the harmonic chain (r = 1, "
           "open markers, dashed), with the fitted order in the legend. Curves that coincide "
           "are said so in the legend.")


def make(results, summary, plan):
    fig, ax = new(7.5, 3.8)
    study = summary["integrator_study"]["ours"]
    colors = {"verlet": "tab:blue", "rk4": "tab:orange", "gear5": "tab:green"}
    names = {"verlet": "Verlet", "rk4": "RK4", "gear5": "Gear5"}
    drawn = []
    for r, ls, face in (("r=0", "-", None), ("r=1", "--", "none")):
        for integ, row in study[r].items():
            dts = np.array([float(k) for k in row["max_energy_error"]])
            errs = np.array(list(row["max_energy_error"].values()))
            order = row["order"]
            label = f"{names[integ]}, ${r.replace('=', ' = ')}$"
            if order is not None:
                label += f" (order {order:.2f})"
            same = [lab for d, e, lab in drawn
                    if d.shape == dts.shape and np.allclose(e, errs, rtol=1e-3, atol=0)]
            if same:
                label += f"; on {same[0].split(' (')[0]}"
            ax.loglog(dts, errs, ls, marker="o" if face is None else "s", mfc=face,
                      color=colors[integ], ms=4 if face is None else 6, label=label)
            drawn.append((dts, errs, label))
    ax.set_xlabel("$\\Delta t$ [s]")
    ax.set_ylabel("$\\max_t |E - E_0|\\,/\\,E_0$")
    fig.legend(fontsize=7, loc="outside right upper")
    return fig
