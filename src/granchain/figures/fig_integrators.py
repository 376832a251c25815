from .common import MS, new, time_axis_ms

NAME = "fig_integrators"
CAPTION = ("Relative energy error versus time for velocity Verlet, RK4 and Gear5 at "
           "dt = 1e-8 s on the paper's chain.")


def make(results, summary, plan):
    fig, ax = new()
    for name, label in (("main_verlet", "Verlet"), ("main_rk4", "RK4"), ("main", "Gear5")):
        d = results[name].data
        ax.loglog(d.t[1:] * MS, d.energy_error[1:], lw=0.6, label=label)
    time_axis_ms(ax)
    ax.set_ylabel("$|E - E_0|\\,/\\,E_0$")
    ax.legend(loc="lower right")
    return fig
