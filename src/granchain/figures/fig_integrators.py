from .common import new

NAME = "fig_integrators"
CAPTION = ("Relative energy error versus time for velocity Verlet, RK4 and Gear5 at "
           "dt = 1e-8 s on the paper's chain.")


def make(results, summary, plan):
    fig, ax = new()
    for name, label in (("main_verlet", "verlet"), ("main_rk4", "rk4"), ("main", "gear5")):
        d = results[name].data
        ax.loglog(d.t[1:], d.energy_error[1:], lw=0.6, label=label)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("|E - E(0)| / E(0)")
    ax.legend()
    return fig
