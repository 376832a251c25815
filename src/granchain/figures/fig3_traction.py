from ..analysis import harmonic_chain_displacements
from .common import MS, new

NAME = "fig3"
CAPTION = ("Curves of displacements for different values for the ratio of the elasticity "
           "constants. The ratio goes from one (harmonic chain) to zero (nonlinear chain). "
           "The propagation time is 10^-2 s. The black dashed curve is the exact "
           "normal-mode solution of the harmonic chain (eq. 10-11); it lies on the r = 1 "
           "curve (drawn wide and pale beneath it so that both show).")


def make(results, summary, plan):
    fig, ax = new(7.0, 3.8)
    for r in plan.traction_ratios:
        res = results["main"] if r == 0.0 else results[f"traction_r{r:g}"]
        d = res.data
        snap = d.sel(t_snap=plan.fig3_time, method="nearest")
        wide = dict(lw=3.0, alpha=0.45) if r == 1.0 else dict(lw=0.9)
        ax.plot(d.bead, snap.u * 1e3, label=f"$r$ = {r:g}", **wide)
    c = results[f"traction_r{plan.traction_ratios[0]:g}"].chain
    exact = harmonic_chain_displacements(c.n, c.stiffness, c.mass, c.delta0, plan.fig3_time)
    ax.plot(range(c.n), exact * 1e3, "k--", lw=0.8,
            label="harmonic, exact (on $r$ = 1)")
    ax.set_xlabel("bead $i$")
    ax.set_ylabel("displacement $u_i$ [mm]")
    ax.set_title(f"$t$ = {plan.fig3_time * MS:.3g} ms")
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0))
    return fig
