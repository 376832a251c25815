from .common import new

NAME = "fig_integrator_study"
CAPTION = ("Maximum relative energy error against the time step for each integrator, on the "
           "no-tension chain (r = 0, solid) and the harmonic chain (r = 1, dashed), with the "
           "fitted order in the legend.")


def make(results, summary, plan):
    fig, ax = new()
    study = summary["integrator_study"]["ours"]
    colors = {"verlet": "tab:blue", "rk4": "tab:orange", "gear5": "tab:green"}
    for r, style in (("r=0", "-o"), ("r=1", "--s")):
        for integ, row in study[r].items():
            dts = [float(k) for k in row["max_energy_error"]]
            errs = list(row["max_energy_error"].values())
            order = row["order"]
            ax.loglog(dts, errs, style, color=colors[integ], ms=4,
                      label=f"{integ} {r} (order {order:.2f})" if order is not None
                      else f"{integ} {r}")
    ax.set_xlabel("dt [s]")
    ax.set_ylabel("max |E - E(0)| / E(0)")
    ax.legend(fontsize=8)
    return fig
