from ..analysis.scaling import front_profiles
from .common import MS, new

NAME = "fig6"
CAPTION = ("Collapse of the front wave shape to a single curve verifying the scaling law for "
           "the bead velocities in the front wave. Four curves corresponding to "
           "t = 0.3, 0.6, 0.9, 1.2 x10^-2 s; alpha = 0.17, beta' = 1/3 and v_f fitted.")


def make(results, summary, plan):
    vf = summary["v_f"]
    alpha, beta = vf["alpha"], vf["beta_prime"]
    fig, ax = new()
    for t, x, v in front_profiles(results["main"], plan.collapse_times):
        ax.plot((x - vf["ours"] * t) / t**beta, v * t**alpha, ".-", ms=3, lw=0.7,
                label=f"$t$ = {t * MS:.3g} ms")
    ax.set_xlabel("$(x_i - v_f\\,t)\\,/\\,t^{1/3}$  [m s$^{-1/3}$]")
    ax.set_ylabel("$v_i\\,t^{\\alpha}$  [m s$^{\\alpha-1}$]")
    ax.set_title(f"$v_f$ = {vf['ours']:.2f} $\\pm$ {vf['stderr']:.2f} $\\pm$ "
                 f"{vf['sys']:.2f} (sys) m/s, "
                 f"$\\alpha$ = {alpha:g}, $\\beta'$ = 1/3")
    ax.legend(loc="upper left")
    return fig
