from ..analysis import harmonic_chain_displacements
from .common import new

NAME = "fig3"
CAPTION = ("Curves of displacements for different values for the ratio of the elasticity "
           "constants. The ratio goes from one (harmonic chain) to zero (nonlinear chain). "
           "The propagation time is 10^-2 s. The black dashed curve is the exact "
           "normal-mode solution of the harmonic chain (eq. 10-11).")


def make(results, summary, plan):
    fig, ax = new()
    for r in plan.traction_ratios:
        res = results["main"] if r == 0.0 else results[f"traction_r{r:g}"]
        d = res.data
        snap = d.sel(t_snap=plan.fig3_time, method="nearest")
        ax.plot(d.bead, snap.u * 1e3, lw=0.9, label=f"r = {r:g}")
    c = results[f"traction_r{plan.traction_ratios[0]:g}"].chain
    exact = harmonic_chain_displacements(c.n, c.stiffness, c.mass, c.delta0, plan.fig3_time)
    ax.plot(range(c.n), exact * 1e3, "k--", lw=0.8, label="harmonic, exact")
    ax.set_xlabel("bead i")
    ax.set_ylabel("displacement u_i [mm]")
    ax.set_title(f"t = {plan.fig3_time:.3g} s", fontsize=10)
    ax.legend()
    return fig
