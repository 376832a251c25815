"""``granchain validate``: every law and excitation against a number computed without
the code under test (a closed form, a published value, or scipy's ``solve_ivp`` with
events at tight tolerance), written as a verification page.

Each case returns a :class:`Case`: what is compared (its definition), the expected
value and where it comes from, ours, the tolerance and whether it passes, and the
curves its figure shows. :func:`run_validation` runs them and writes
``report.html`` (self-contained: the figures are embedded), ``summary.json`` and
``data/<case>.npz`` (the arrays of each figure). ``quick`` runs shorter versions of the
same cases (what the test suite runs).
"""

from __future__ import annotations

import base64
import html
import io
import json
import math
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from ._version import __version__
from .errors import ConfigError

MARKER = ".granchain-validate"


@dataclass
class Case:
    """One verification: ``ours`` against ``expected`` within ``tolerance`` (absolute,
    in ``unit``); ``reference``: where the expected value comes from; ``quantity``: the
    definition of the compared number; ``curves``: (label, x, y, style) drawn in its
    figure, with ``xlabel``/``ylabel``."""

    name: str
    title: str
    quantity: str
    reference: str
    expected: float
    ours: float
    tolerance: float
    unit: str = "1"
    note: str = ""
    xlabel: str = ""
    ylabel: str = ""
    curves: list = field(default_factory=list)
    log: bool = False
    logx: bool = False
    xlim: tuple | None = None
    ylim: tuple | None = None
    seconds: float = 0.0

    @property
    def passed(self) -> bool:
        """Whether ours is within the tolerance of expected."""
        return bool(abs(self.ours - self.expected) <= self.tolerance)

    def summary(self) -> dict:
        """The case as summary.json records it: every field but the curves, with passed and
        the difference."""
        out = {k: v for k, v in asdict(self).items() if k != "curves"}
        out["passed"] = self.passed
        out["difference"] = self.ours - self.expected
        return out


def _simulate(data: dict, initial=None):
    from .config import config_from_dict
    from .integrate import run_simulation

    cfg = config_from_dict(data)
    result = run_simulation(cfg.chain, cfg.run, initial=initial)
    if result.status != "completed":
        raise RuntimeError(f"the run did not complete: {result.message}")
    return cfg, result


STEEL = {"radius": 5e-3, "density": 7850.0}
HERTZ = {"law": "hertz", "young": 2e11, "poisson": 0.3}


# -- the Toda lattice's exact soliton

def toda_soliton(t, n, start, kappa=1.0):
    """(u, v) of the one-soliton solution of the Toda lattice (a = b = m = 1):
    e^(-r_n) = 1 + sinh^2 kappa sech^2(kappa n - sinh(kappa) t).

    Args:
        t: the time [s] (a = b = m = 1: scaled units).
        n: the sites.
        start: where the soliton is at t = 0 [site].
        kappa: its inverse width.

    Returns:
        (u, v) of each site.
    """
    from scipy.special import expit

    beta = math.sinh(kappa)
    i = np.arange(n)
    before = 2 * (kappa * (i - 1 - start) - beta * t)
    here = 2 * (kappa * (i - start) - beta * t)
    u = np.logaddexp(0, before) - np.logaddexp(0, here) + 2 * kappa
    v = -2 * beta * (expit(before) - expit(here))
    return u, v


def case_toda(quick: bool) -> Case:
    """Toda lattice (a = b = m = 1): RK4 against the exact one-soliton solution, kappa = 1.

    Args:
        quick: the shorter case of ``granchain validate --quick``.

    Returns:
        The :class:`Case`, with what was compared, the numbers and whether it passed.
    """
    n, start, t_end = (100, 30, 20.0) if quick else (160, 40, 40.0)
    unit_mass = {"radius": 0.5, "density": 1.0 / (4.0 / 3.0 * math.pi * 0.125)}
    _, res = _simulate({"chain": {"n": n, **unit_mass}, "contact": {"law": "toda", "a": 1.0,
                                                                     "b": 1.0},
                        "boundary": {"left": "free"},
                        "run": {"t_end": t_end, "dt": 0.005, "integrator": "rk4",
                                "sample_every": t_end / 40, "snapshots": [t_end],
                                "window": False}},
                       initial=toda_soliton(0.0, n, start))
    exact, _ = toda_soliton(t_end, n, start)
    u = res.data.u.values[-1]
    error = float(np.max(np.abs(u - exact)) / 2.0)
    sites = math.sinh(1.0) * t_end
    return Case("toda_soliton", "Toda lattice: the exact soliton", "max |u_n - u_n,exact| / "
                f"(2 kappa) after {sites:.0f} site passages (RK4, dt = 0.005)",
                "closed form (Toda 1967), kappa = 1", 0.0, error, 1e-9,
                xlabel="site $n$", ylabel="$u_n$",
                curves=[("exact", np.arange(n), exact, "-"), ("granchain", np.arange(n), u,
                                                              "o")])


def case_harmonic_chain(quick: bool) -> Case:
    """The paper's harmonic chain (r = 1): Gear5 against the exact normal-mode solution.

    Args:
        quick: the shorter case of ``granchain validate --quick``.

    Returns:
        The :class:`Case`, with what was compared, the numbers and whether it passed.
    """
    from .analysis import harmonic_chain_displacements

    n, t = (300, 1e-3) if quick else (1500, 4e-3)
    chain = {"n": n, "traction_ratio": 1.0}
    cfg, res = _simulate({"chain": chain, "run": {"t_end": t, "dt": 1e-8, "integrator":
                                                   "gear5", "snapshots": [t],
                                                   "window": False}})
    c = cfg.chain
    exact = harmonic_chain_displacements(c.n, c.stiffness, c.mass, c.delta0, t)
    u = res.data.u.values[-1]
    error = float(np.max(np.abs(u - exact)) / c.delta0)
    return Case("harmonic_chain", "The paper's harmonic chain (r = 1): exact normal modes",
                f"max |u_i - u_i,exact| / delta0 at t = {t:g} s (Gear5, dt = 1e-8 s)",
                "closed form: the chain's normal modes (the paper's eq. 10-11)", 0.0, error,
                1e-6, xlabel="bead $i$", ylabel="$u_i / \\delta_0$",
                curves=[("exact", np.arange(n), exact / c.delta0, "-"),
                        ("granchain", np.arange(n), u / c.delta0, "--")])


# -- Hertz solitary waves

def _hertz_striker(v0, n=150, steps=16000, per_tau=200):
    chain = {"n": n, **STEEL}
    from .config import config_from_dict

    probe = config_from_dict({"chain": chain, "contact": HERTZ,
                              "excitation": {"kind": "striker", "velocity": v0}}).chain
    tau = (probe.mass * v0**-0.5 / probe.law.prefactor) ** (1 / 2.5)
    dt = tau / per_tau
    return _simulate({"chain": chain, "contact": HERTZ,
                      "excitation": {"kind": "striker", "velocity": v0},
                      "run": {"t_end": steps * dt, "dt": dt, "integrator": "rk4",
                              "sample_every": 20 * dt, "snapshots": [steps * dt],
                              "record_maxima": True}})


def lammps_reference() -> dict:
    """The LAMMPS run of the paper's no-tension chain at 1 ms
    (benchmarks/lammps_reference.py wrote it)."""
    return json.loads((Path(__file__).parent / "data" / "lammps_no_tension_1ms.json")
                      .read_text())


def case_no_tension_lammps(quick: bool) -> Case:
    """The paper's chain (r = 0) against LAMMPS: the same velocity Verlet in both codes.

    Args:
        quick: the shorter case of ``granchain validate --quick``.

    Returns:
        The :class:`Case`, with what was compared, the numbers and whether it passed.
    """
    ref = lammps_reference()
    c = ref["chain"]
    _, res = _simulate({"chain": {"n": c["n"], "radius": c["radius"], "density": c["density"],
                                  "stiffness": c["stiffness"], "delta0": c["delta0"],
                                  "traction_ratio": 0.0},
                        "run": {"t_end": ref["t"], "dt": ref["dt"], "integrator": "verlet",
                                "snapshots": [ref["t"]], "sample_every": ref["t"] / 10}})
    v = res.data.v.values[-1]
    front = int(np.argmax(v[1:])) + 1
    lo, hi = ref["lo"], ref["hi"]
    theirs = np.array(ref["velocities"])
    difference = float(np.max(np.abs(v[lo:hi] - theirs)) / ref["front_amplitude"])
    if front != ref["front_index"]:
        difference = math.inf  # another front: no agreement to speak of
    beads = np.arange(lo, hi)
    return Case("no_tension_lammps", "The paper's no-tension chain against LAMMPS",
                f"max |v_i - v_i,LAMMPS| / A over beads {lo}..{hi - 1} around the front at "
                f"t = {ref['t']:g} s (velocity Verlet, dt = {ref['dt']:g} s, in both codes)",
                f"independent code: LAMMPS ({ref['lammps']}), pair_style gran/hooke without "
                "damping or tangential stiffness (benchmarks/lammps_reference.py)",
                0.0, difference, 1e-8,
                note=f"front at bead {front} (LAMMPS {ref['front_index']}), amplitude A = "
                     f"{float(v[front]):.12g} m/s (LAMMPS {ref['front_amplitude']:.12g}). "
                     "LAMMPS works in absolute coordinates (x ~ 15 m), so its "
                     "displacements carry ~1e-15 m of rounding",
                xlabel="bead $i$", ylabel="$v_i$ [m/s]",
                curves=[("LAMMPS", beads, theirs, "-"), ("granchain", beads, v[lo:hi], "o")])


def case_nesterenko(quick: bool) -> Case:
    """Hertz striker of a bead's mass: the solitary wave's speed against Nesterenko's
    long-wave solution.

    Args:
        quick: the shorter case of ``granchain validate --quick``.

    Returns:
        The :class:`Case`, with what was compared, the numbers and whether it passed.
    """
    cfg, res = _hertz_striker(1.0, steps=12000 if quick else 16000)
    chain = cfg.chain
    a = 2 * STEEL["radius"]
    d = res.data
    t = d.t.values
    late = t > 0.5 * t[-1]
    speed = float(np.polyfit(t[late], d.front_centroid.values[late], 1)[0] * a)
    front = int(d.front_index.values[-1])
    reached = d.force_max.values[front // 3:2 * front // 3]
    f_m = float(np.median(reached))
    xi_m = (f_m / chain.law.prefactor) ** (2 / 3) / a
    c2 = chain.law.prefactor * a**2.5 / chain.mass
    expected = math.sqrt(0.8 * c2 * math.sqrt(xi_m))
    return Case("nesterenko_speed", "Hertz: Nesterenko's solitary wave",
                "speed of the solitary wave a striker of a bead's mass launches (line fit "
                "of the front centroid, second half), at its measured peak force",
                "published: Nesterenko's long-wave solution, V^2 = (4/5) c^2 xi_m^(1/2) "
                "(good to a few percent for the discrete chain)", expected, speed,
                0.03 * expected, unit="m s-1",
                note=f"peak force {f_m:.4g} N; the long-wave solution is an approximation, "
                     "hence the 3 % tolerance", xlabel="$t$ [ms]",
                ylabel="front centroid [bead]",
                curves=[("granchain", t * 1e3, d.front_centroid.values, "-"),
                        ("Nesterenko's speed", t[late] * 1e3,
                         d.front_centroid.values[late][0] + expected / a
                         * (t[late] - t[late][0]), "--")])


def case_hertz_symmetry(quick: bool) -> Case:
    """Hertz: the solitary wave's energy share at v0 = 1 and 1e-3 m/s, equal by the law's
    scaling symmetry.

    Args:
        quick: the shorter case of ``granchain validate --quick``.

    Returns:
        The :class:`Case`, with what was compared, the numbers and whether it passed.
    """
    shares = []
    for v0 in (1.0, 1e-3):
        cfg, res = _hertz_striker(v0, steps=8000 if quick else 16000)
        energy = 0.5 * cfg.chain.mass * v0**2
        shares.append(float(res.data.front_energy[-1]) / energy)
    return Case("hertz_v0_symmetry", "Hertz: the energy share of the solitary wave does not "
                "depend on v0", "front energy / striker energy at v0 = 1e-3 m/s, against "
                "the same at v0 = 1 m/s (runs at equal scaled times)",
                "exact symmetry of the law: t -> t v0^(1/5) maps one run onto the other",
                shares[0], shares[1], 1e-6 * shares[0],
                note=f"share {shares[0]:.8f} at 1 m/s", xlabel="striker speed $v_0$ [m/s]",
                ylabel="front energy / striker energy", logx=True,
                ylim=(shares[0] * (1 - 3e-6), shares[0] * (1 + 3e-6)),
                curves=[("granchain", [1.0, 1e-3], shares, "o")])


def case_dimer_band_edges(quick: bool) -> Case:
    """A precompressed steel-aluminium dimer, kicked: the force spectrum at a contact
    lies in the acoustic and optical bands of the linearised chain, and its highest
    peak is the optical band's top, sqrt(2 K (1/m1 + 1/m2)).

    Args:
        quick: the shorter case of ``granchain validate --quick``.

    Returns:
        The :class:`Case`, with what was compared, the numbers and whether it passed.
    """
    n = 200
    pattern = [{"radius": 5e-3, "density": 7850.0}, {"radius": 5e-3, "density": 2700.0}]
    base = {"chain": {"n": n, **STEEL, "pattern": pattern}, "contact": HERTZ,
            "boundary": {"left": "held", "precompression": 10.0},
            "excitation": {"kind": "velocity", "beads": [100], "velocity": 1e-6}}
    from .config import config_from_dict

    model = config_from_dict(base).chain.model()
    k2 = float(model.stiffness_at(0.0, 1.0))  # (3/2) A ds^(1/2), every contact alike
    m1, m2 = float(model.masses[0]), float(model.masses[1])
    top = math.sqrt(2 * k2 * (1 / m1 + 1 / m2))
    acoustic, optical = math.sqrt(2 * k2 / m1), math.sqrt(2 * k2 / m2)
    dt = 0.05 / top
    steps = int(round((4000 if quick else 20000) / top / dt / 4)) * 4
    _, res = _simulate({**base, "run": {"t_end": steps * dt, "dt": dt, "integrator": "rk4",
                                        "sample_every": 4 * dt, "sensors": [100],
                                        "max_energy_error": 0.05}})
    f = res.data.contact_force.values[:, 0]
    power = np.abs(np.fft.rfft((f - f.mean()) * np.hanning(f.size))) ** 2
    omega = 2 * math.pi * np.fft.rfftfreq(f.size, 4 * dt)
    peak = float(omega[np.argmax(power * (omega > 0.5 * (acoustic + optical)))])
    gap = power[(omega > 1.02 * acoustic) & (omega < 0.98 * optical)].max() / power.max()
    resolution = 2 * math.pi / (steps * dt)
    return Case("dimer_band_edges", "Precompressed dimer: the optical band's top",
                "frequency of the highest spectral peak of a contact force after a small "
                "kick [rad/s]",
                "closed form: the linearised dimer's band edges, acoustic top sqrt(2K/m1), "
                "optical sqrt(2K/m2) to sqrt(2K(1/m1 + 1/m2)), K = (3/2) A ds^(1/2)",
                top, peak, 2 * resolution + 1e-3 * top, unit="rad s-1",
                note=f"power in the gap ({acoustic:.4g} to {optical:.4g} rad/s) "
                     f"{gap:.2e} of the peak", xlabel="$\\omega$ [rad/s]",
                ylabel="power (normalised)", log=True, xlim=(0.0, 1.3 * top),
                curves=[("granchain", omega, power / power.max(), "-"),
                        ("acoustic top", [acoustic, acoustic], [1e-12, 1], ":"),
                        ("optical bottom", [optical, optical], [1e-12, 1], ":"),
                        ("optical top", [top, top], [1e-12, 1], "--")])


# -- two beads in collision

def _two_beads(contact, integrator, dt, t_end=2e-4, velocity=1.0, chain=None,
               run=None):
    cfg, res = _simulate({"chain": {"n": 2, **(chain or {})}, "contact": contact,
                          "excitation": {"kind": "striker", "velocity": velocity},
                          "run": {"t_end": t_end, "dt": dt, "integrator": integrator,
                                  "sample_every": 1e-6, "snapshots": [t_end],
                                  **(run or {})}})
    v = res.data.v.values[-1]
    return cfg, res, (v[1] - v[0]) / velocity


def spring_dashpot_restitution(k, c, mass, rule, v=1.0):
    """e of two equal beads of ``mass`` through a spring k and a dashpot c: the textbook
    rule's exp(-zeta pi / sqrt(1 - zeta^2)); when the contact ends with its force, the
    rate at the first root of k delta + c d(delta)/dt of the damped oscillation.

    Args:
        k: the spring's stiffness [N/m].
        c: the dashpot's coefficient [N s/m].
        mass: each bead's mass [kg].
        rule: "overlap" (the textbook end) or "force".
        v: the approach speed [m/s] (e does not depend on it).

    Returns:
        The coefficient of restitution e [dimensionless].
    """
    from scipy.optimize import brentq

    mu = mass / 2.0
    w = math.sqrt(k / mu)
    zeta = c / (2.0 * math.sqrt(k * mu))
    if rule == "overlap":
        return math.exp(-zeta * math.pi / math.sqrt(1.0 - zeta**2))
    wd = w * math.sqrt(1.0 - zeta**2)

    def overlap(t):
        return v / wd * math.exp(-zeta * w * t) * math.sin(wd * t)

    def rate(t):
        return v * math.exp(-zeta * w * t) * (math.cos(wd * t) - zeta * w / wd
                                               * math.sin(wd * t))

    end = brentq(lambda t: k * overlap(t) + c * rate(t), 0.5 * math.pi / wd, math.pi / wd)
    return -rate(end) / v


def _dashpot_case(rule: str) -> Case:
    k, c, dt = 1e7, 20.0, 1e-8
    cfg, res, e = _two_beads({"damping": c, "end_of_contact": rule}, "rk4", dt,
                             chain={"stiffness": k}, run={"sensors": [0]})
    mass = cfg.chain.mass
    exact = spring_dashpot_restitution(k, c, mass, rule)
    if rule == "force":
        tolerance, how = 2e-7, "2e-7"
        source = ("closed form: -d(delta)/dt / v at the first root of k delta + c "
                  "d(delta)/dt = 0 of the damped oscillation")
    else:
        tolerance = c * exact * dt / (mass / 2.0)
        how = "the momentum of the force jump at the contact's end over one step"
        source = "closed form: e = exp(-pi zeta / sqrt(1 - zeta^2)) (the textbook rule)"
    t = res.data.t.values
    return Case(f"dashpot_{rule}_rule", "Spring and dashpot, contact ending with its "
                + ("force (never pulling)" if rule == "force" else "overlap (textbook)"),
                "coefficient of restitution of two beads (k = 1e7 N/m, c = 20 N s/m, "
                "v = 1 m/s; RK4, dt = 1e-8 s)", source, exact, e, tolerance,
                note=f"tolerance: {how}", xlabel="$t$ [ms]", ylabel="contact force [N]",
                curves=[("granchain", t * 1e3, res.data.contact_force.values[:, 0], "-")])


def case_dashpot_force(quick: bool) -> Case:
    """Two beads through a spring and dashpot, contact ending with its force: e against its
    closed form.

    Args:
        quick: the shorter case of ``granchain validate --quick``.

    Returns:
        The :class:`Case`, with what was compared, the numbers and whether it passed.
    """
    return _dashpot_case("force")


def case_dashpot_overlap(quick: bool) -> Case:
    """Two beads through a spring and dashpot, contact ending with its overlap: e against
    the textbook closed form.

    Args:
        quick: the shorter case of ``granchain validate --quick``.

    Returns:
        The :class:`Case`, with what was compared, the numbers and whether it passed.
    """
    return _dashpot_case("overlap")


def kuwabara_kono_restitution(prefactor, mass, gamma, v):
    """solve_ivp (DOP853, rtol 1e-12) of mu x'' = -A x^(3/2) - (3/2) A gamma x^(1/2) x',
    until the force reaches zero.

    Args:
        prefactor: A [N/m^1.5].
        mass: each bead's mass [kg].
        gamma: the viscous time [s].
        v: the approach speed [m/s].

    Returns:
        The coefficient of restitution e [dimensionless].
    """
    from scipy.integrate import solve_ivp

    mu = mass / 2.0

    def force(y):
        x, w = max(y[0], 0.0), y[1]
        return prefactor * x**1.5 + 1.5 * prefactor * gamma * math.sqrt(x) * w

    def ends(t, y):
        return force(y) if t > 0 and y[1] < 0 else 1.0

    ends.terminal, ends.direction = True, -1
    sol = solve_ivp(lambda t, y: [y[1], -force(y) / mu], (0.0, 1.0), [0.0, v],
                    method="DOP853", rtol=1e-12, atol=1e-20, events=ends)
    return -sol.y_events[0][0][1] / v


def case_kuwabara_kono(quick: bool) -> Case:
    """Two beads under Kuwabara-Kono's law: the coefficient of restitution against
    solve_ivp.

    Args:
        quick: the shorter case of ``granchain validate --quick``.

    Returns:
        The :class:`Case`, with what was compared, the numbers and whether it passed.
    """
    gamma, v = 2e-6, 0.5
    cfg, res, e = _two_beads({**HERTZ, "viscous": gamma}, "rk4", 2e-9, t_end=1e-4,
                             velocity=v, chain=STEEL, run={"sensors": [0]})
    exact = kuwabara_kono_restitution(cfg.chain.law.prefactor, cfg.chain.mass, gamma, v)
    t = res.data.t.values
    return Case("kuwabara_kono", "Viscoelastic Hertz (Kuwabara and Kono): restitution",
                "coefficient of restitution of two steel beads (gamma = 2e-6 s, v = 0.5 "
                "m/s; RK4, dt = 2e-9 s)",
                "independent solver: solve_ivp (DOP853, rtol 1e-12) with an event at zero "
                "force", exact, e, 1e-6, xlabel="$t$ [ms]", ylabel="contact force [N]",
                curves=[("granchain", t * 1e3, res.data.contact_force.values[:, 0], "-")])


def case_kuwabara_kono_one_fifth(quick: bool) -> Case:
    """1 - e grows as v^(1/5) at small damping: the slope of log(1 - e) on log v.

    Args:
        quick: the shorter case of ``granchain validate --quick``.

    Returns:
        The :class:`Case`, with what was compared, the numbers and whether it passed.
    """
    gamma = 2e-7
    speeds = [1 / 32, 1.0] if quick else [1 / 1024, 1 / 32, 1.0]
    losses = []
    for v in speeds:
        root = v**0.2  # the collision's time scales as v^(-1/5)
        _, _, e = _two_beads({**HERTZ, "viscous": gamma}, "rk4", 1e-9 / root,
                             t_end=2e-4 / root, velocity=v, chain=STEEL)
        losses.append(1.0 - e)
    slope = float(np.polyfit(np.log(speeds), np.log(losses), 1)[0])
    return Case("kuwabara_kono_one_fifth", "Viscoelastic Hertz: 1 - e ~ v^(1/5) at small "
                "damping", "slope of log(1 - e) against log v (gamma = 2e-7 s, "
                f"v = {', '.join(f'{v:.3g}' for v in speeds)} m/s)",
                "closed form: the leading order in gamma of the scaled collision "
                "(Ramirez, Poschel, Brilliantov & Schwager 1999)", 0.2, slope, 0.01,
                note=f"1 - e = {', '.join(f'{x:.4g}' for x in losses)}", xlabel="$v$ [m/s]",
                ylabel="$1 - e$", log=True, logx=True,
                curves=[("granchain", speeds, losses, "o-"),
                        ("slope 1/5", speeds, losses[-1] * (np.array(speeds) / speeds[-1])
                         ** 0.2, "--")])


def case_unequal_spheres(quick: bool) -> Case:
    """Hertz, steel on aluminium spheres: the contact duration against its closed form.

    Args:
        quick: the shorter case of ``granchain validate --quick``.

    Returns:
        The :class:`Case`, with what was compared, the numbers and whether it passed.
    """
    from scipy.special import gamma as gamma_fn

    from .contact import hertz_prefactor

    steel = {**STEEL, "young": 2e11, "poisson": 0.3}
    aluminium = {"radius": 3e-3, "density": 2700.0, "young": 7e10, "poisson": 0.33}
    v, dt = 0.2, 5e-9
    cfg, res, _ = _two_beads(HERTZ, "rk4", dt, t_end=8e-5, velocity=v,
                             chain={**STEEL, "pattern": [steel, aluminium]},
                             run={"sample_every": dt, "sensors": [0]})
    m1, m2 = (float(m) for m in res.data.mass.values)
    a = hertz_prefactor(2e11, 0.3, 5e-3, 3e-3, 7e10, 0.33)
    delta_max = (5.0 * m1 * m2 / (m1 + m2) * v * v / (4.0 * a)) ** 0.4
    expected = 2.0 * math.sqrt(math.pi) * gamma_fn(1.4) / gamma_fn(0.9) * delta_max / v
    force = res.data.contact_force.values[:, 0]
    pressed = np.flatnonzero(force > 0.0)
    duration = float((pressed[-1] - pressed[0] + 1) * dt)
    t = res.data.t.values
    return Case("unequal_spheres", "Hertz: steel on aluminium, spheres of 5 and 3 mm",
                "duration of the contact [s] (sampled every step)",
                "closed form: t_c = 2 sqrt(pi) Gamma(7/5) / Gamma(9/10) delta_max / v, "
                "A = (4/3) E* sqrt(R_eff) from both beads' radii and materials", expected,
                duration, 2 * dt, unit="s", xlabel="$t$ [ms]", ylabel="contact force [N]",
                curves=[("granchain", t * 1e3, force, "-")])


def case_tapered(quick: bool) -> Case:
    """The energy a tapered Hertz chain carries past its middle, against q.

    Args:
        quick: the shorter case of ``granchain validate --quick``.

    Returns:
        The :class:`Case`, with what was compared, the numbers and whether it passed.
    """

    from .contact import hertz_prefactor

    n, v, t_end = 12, 0.3, 2e-4
    tapers = [0.0, 0.08] if quick else [0.0, 0.04, 0.08, 0.12]
    ours, theirs = [], []
    for q in tapers:
        _, res = _simulate({"chain": {"n": n, **STEEL, "taper": q}, "contact": HERTZ,
                            "excitation": {"kind": "striker", "velocity": v},
                            "run": {"t_end": t_end, "dt": 1e-8, "integrator": "rk4",
                                    "snapshots": [t_end], "sample_every": 1e-6,
                                    "sensors": [n - 2]}})
        radii = res.data.radius.values
        masses = res.data.mass.values
        a = np.array([hertz_prefactor(2e11, 0.3, radii[j], radii[j + 1])
                      for j in range(n - 1)])

        v_ivp, _ = striker_by_solve_ivp(res, a, v)
        half = slice(n // 2, n)
        e0 = 0.5 * masses[0] * v * v
        ours.append(float(np.sum(0.5 * masses[half] * res.data.v.values[-1][half] ** 2)) / e0)
        theirs.append(float(np.sum(0.5 * masses[half] * v_ivp[half] ** 2)) / e0)
    worst = int(np.argmax(np.abs(np.array(ours) - np.array(theirs))))
    return Case("tapered_chain", "Tapered Hertz chain: the kinetic energy past its middle",
                f"kinetic energy of beads {n // 2}..{n - 1} at t = {t_end:g} s over the "
                f"striker's, at the taper where it differs most (q = {tapers[worst]:g})",
                "independent solver: solve_ivp (DOP853, rtol 1e-12) of the same chain",
                theirs[worst], ours[worst], 1e-6, xlabel="taper $q$",
                ylabel="energy share past the middle",
                curves=[("solve_ivp", tapers, theirs, "s-"), ("granchain", tapers, ours,
                                                             "o--")])


def hertz_in_series(prefactor: float, masses, v: float, t_end: float):
    """The final velocities [m/s] of a striker at v [m/s] on a chain of ``masses`` [kg]
    whose neighbours interact through two Hertz contacts of ``prefactor`` A [N/m^1.5] in
    series, with a massless bead between them: in force balance it halves the overlap, so
    F = A (delta / 2)^(3/2) = 2^(-3/2) A delta^(3/2). By solve_ivp (DOP853, rtol 1e-12).

    Args:
        prefactor: A of each of the two contacts [N/m^1.5].
        masses: the beads the massless ones join [kg].
        v: the striker's speed [m/s] (bead 0; the others at rest, just touching).
        t_end: the time [s] of the velocities returned.

    Returns:
        The velocities [m/s] at t_end.
    """
    from scipy.integrate import solve_ivp

    masses = np.asarray(masses, dtype=np.float64)
    n = masses.size
    a_eff = prefactor * 2.0**-1.5

    def rhs(t, y):
        f = a_eff * np.maximum(y[:n - 1] - y[1:n], 0.0) ** 1.5
        return np.concatenate((y[n:], (np.concatenate(([0.0], f))
                                       - np.concatenate((f, [0.0]))) / masses))

    y0 = np.zeros(2 * n)
    y0[n] = v
    return solve_ivp(rhs, (0.0, t_end), y0, method="DOP853", rtol=1e-12,
                     atol=1e-18).y[n:, -1]


def case_decorated(quick: bool) -> Case:
    """A decorated Hertz chain (small beads between large ones): as the small beads'
    mass m goes to zero, the large beads move as a uniform chain of two contacts in
    series, and the difference closes at order 1 in m/M.

    Args:
        quick: the shorter case of ``granchain validate --quick``.

    Returns:
        The :class:`Case`, with what was compared, the numbers and whether it passed.
    """
    big, small, v, cells = 5e-3, 2e-3, 0.5, 15
    young, poisson = HERTZ["young"], HERTZ["poisson"]
    n = 2 * cells + 1  # large beads at both ends
    heavy = 4.0 / 3.0 * math.pi * big**3 * STEEL["density"]
    # each contact joins a large and a small sphere of one steel: written out, not the
    # code's own prefactor
    a = (4.0 / 3.0) * young / (2.0 * (1.0 - poisson**2)) * math.sqrt(big * small
                                                                      / (big + small))
    tau = (heavy / a) ** 0.4 * v ** -0.2
    ratios = [1e-2, 1e-3] if quick else [1e-2, 1e-3, 1e-4]
    errors, shares = [], []
    for ratio in ratios:
        dt = float(f"{tau * math.sqrt(ratio) / 100:.1e}")  # the small beads' time scale
        steps = int(round(12 * tau / dt / 10)) * 10
        t_end = steps * dt
        cell = [{"radius": big, "mass": heavy}, {"radius": small, "mass": ratio * heavy}]
        _, res = _simulate({"chain": {"n": n, **STEEL, "pattern": cell}, "contact": HERTZ,
                            "excitation": {"kind": "striker", "velocity": v},
                            "run": {"t_end": t_end, "dt": dt, "integrator": "rk4",
                                    "snapshots": [t_end], "sample_every": t_end / 10,
                                    "window": False}})
        velocities = res.data.v.values[-1]
        series = hertz_in_series(a, np.full(cells + 1, heavy), v, t_end)
        errors.append(float(np.max(np.abs(velocities[::2] - series)) / v))
        shares.append(float(np.sum(ratio * velocities[1::2] ** 2) / v**2))
    order, _ = _convergence(ratios, errors, 1)
    scaled = [e / x for e, x in zip(errors, ratios, strict=True)]  # flat at order 1
    return Case("decorated_chain", "Decorated Hertz chain: a light decoration is two "
                "contacts in series",
                f"observed order in m/M of max |v_i - v_i,series| / v over the large beads "
                f"at t = 12 tau (m/M = {', '.join(f'{x:g}' for x in ratios)}; spheres of 5 "
                f"and 2 mm, {cells} cells, striker at {v:g} m/s; RK4, dt = tau (m/M)^(1/2) "
                "/ 100)",
                "closed form: a massless small bead in force balance halves the overlap, "
                "so the large beads interact as 2^(-3/2) A delta^(3/2), A = (4/3) E* "
                "sqrt(R r / (R + r)); that chain by solve_ivp (DOP853, rtol 1e-12). The "
                "small beads' neglected inertia and rattling are of order m/M", 1.0, order,
                0.1,
                note=f"errors {', '.join(f'{x:.3g}' for x in errors)}; the small beads hold "
                     f"{', '.join(f'{x:.2g}' for x in shares)} of the striker's energy",
                xlabel="$m / M$",
                ylabel="max $|v_i - v_{i,\\mathrm{series}}|\\, /\\, (v\\, m / M)$",
                logx=True, ylim=(0.0, 1.5 * max(scaled)),
                curves=[("granchain (flat: order 1)", ratios, scaled, "o-")])


def striker_by_solve_ivp(result, prefactor: float, v: float):
    """The final velocities [m/s] of the run ``result`` (a striker at v [m/s] on beads at
    rest, uniform Hertz prefactor [N/m^1.5]) by solve_ivp (DOP853, rtol 1e-12) of the
    same masses, and ``max |v_i - v_i,ivp| / v`` against the run's.

    Args:
        result: the run (:class:`~granchain.Result`).
        prefactor: the Hertz prefactor A [N/m^1.5].
        v: the striker's speed [m/s].

    Returns:
        (the velocities [m/s] by solve_ivp, the largest difference relative to v).
    """
    from scipy.integrate import solve_ivp

    masses = result.data.mass.values
    n = masses.size

    def rhs(t, y):
        u, w = y[:n], y[n:]
        f = prefactor * np.maximum(u[:-1] - u[1:], 0.0) ** 1.5
        return np.concatenate((w, (np.concatenate(([0.0], f))
                                   - np.concatenate((f, [0.0]))) / masses))

    y0 = np.zeros(2 * n)
    y0[n] = v
    v_ivp = solve_ivp(rhs, (0.0, float(result.data.t[-1])), y0, method="DOP853",
                      rtol=1e-12, atol=1e-18).y[n:, -1]
    return v_ivp, float(np.max(np.abs(result.data.v.values[-1] - v_ivp)) / v)


def _collision_time(probe: dict, v: float) -> float:
    """The Hertz collision time scale (m / A)^(2/5) v^(-1/5) [s] of a bead of the chain
    ``probe`` (a configuration) met at v [m/s]."""
    from .config import config_from_dict

    bead = 4.0 / 3.0 * math.pi * STEEL["radius"] ** 3 * STEEL["density"]
    return (bead / config_from_dict(probe).chain.law.prefactor) ** 0.4 * v ** -0.2


def case_heavy_striker(quick: bool) -> Case:
    """A striker five times a bead's mass launches a train of solitary waves (Job, Melo,
    Sokolow and Sen 2007): the velocity profile against an independent solver.

    Args:
        quick: the shorter case of ``granchain validate --quick``.

    Returns:
        The :class:`Case`, with what was compared, the numbers and whether it passed.
    """
    n, ratio, v = (40, 5.0, 0.1) if quick else (80, 5.0, 0.1)
    bead = 4.0 / 3.0 * math.pi * STEEL["radius"] ** 3 * STEEL["density"]
    probe = {"chain": {"n": n, **STEEL}, "contact": HERTZ,
             "excitation": {"kind": "striker", "velocity": v, "mass": ratio * bead}}
    from .config import config_from_dict

    prefactor = config_from_dict(probe).chain.law.prefactor
    tau = _collision_time(probe, v)
    dt = float(f"{tau / 200:.1e}")
    stride = round(0.6 * n * tau / dt / 50)  # the leading wave a little past the middle
    t_end = 50 * stride * dt
    _, res = _simulate({**probe, "run": {"t_end": t_end, "dt": dt, "integrator": "rk4",
                                         "snapshots": [t_end], "sample_every": stride * dt,
                                         "window": False}})
    v_ivp, error = striker_by_solve_ivp(res, prefactor, v)
    ours = res.data.v.values[-1]
    peaks = [i for i in range(1, n - 1) if v_ivp[i] > v_ivp[i - 1] and v_ivp[i] >= v_ivp[i + 1]
             and v_ivp[i] > 0.05 * v]
    beads = np.arange(n)
    return Case("heavy_striker", "A heavy striker (M = 5 m): a train of solitary waves",
                f"max |v_i - v_i,ivp| / v at t = {t_end:.3g} s (striker at {v:g} m/s on "
                f"{n - 1} steel Hertz beads; RK4, dt = {dt:g} s)",
                "independent solver: solve_ivp (DOP853, rtol 1e-12) of the same chain",
                0.0, error, 1e-7,
                note=f"{len(peaks)} velocity peaks above 5 % of v in the solve_ivp profile "
                     f"(beads {', '.join(str(i) for i in peaks)})",
                xlabel="bead $i$", ylabel="$v_i / v$",
                curves=[("solve_ivp", beads, v_ivp / v, "-"),
                        ("granchain", beads, ours / v, "o")])


def _disordered_striker(n, spread, seed, v=0.1, record=True, per_tau=50):
    """A striker at v [m/s] on n steel Hertz beads whose masses are uniform in
    [1 - spread, 1 + spread] times a bead's (seed: the draw), run with RK4 at
    dt = tau/per_tau until the pulse has crossed about 0.9 n beads; the config and the
    result. (Equal radii: every contact has the uniform chain's law, so these runs share
    the compiled loop of the other Hertz striker cases.)"""
    chain = {"n": n, **STEEL, "disorder": {"of": "mass", "spread": spread, "seed": seed}}
    probe = {"chain": chain, "contact": HERTZ, "excitation": {"kind": "striker",
                                                              "velocity": v}}
    tau = _collision_time(probe, v)
    dt = float(f"{tau / per_tau:.1e}")
    steps = int(0.9 * n * tau / dt)
    run = {"t_end": steps * dt, "dt": dt, "integrator": "rk4", "snapshots": [steps * dt],
           "sample_every": dt if record else steps * dt, "record_maxima": record}
    return _simulate({**probe, "run": run})


def decay_per_bead(force_max, first=30, margin=20):
    """kappa [1/bead]: minus the slope of log F_max,j on j, from contact ``first`` to
    ``margin`` contacts before the last one the pulse reached.

    Args:
        force_max: the largest force each contact felt [N].
        first: the first contact of the fit.
        margin: the contacts left out before the last one reached.
    """
    last = int(np.flatnonzero(force_max > 0.0)[-1]) - margin
    j = np.arange(first, last)
    return float(-np.polyfit(j, np.log(force_max[first:last]), 1)[0])


def case_disorder(quick: bool) -> Case:
    """A pulse in a chain of random masses decays exponentially; its mean decay per bead
    over seeds, against the spread; and one disordered chain against solve_ivp.

    Args:
        quick: the shorter case of ``granchain validate --quick``.

    Returns:
        The :class:`Case`, with what was compared, the numbers and whether it passed.
    """
    n, seeds, spreads = (200, 8, [0.05, 0.1]) if quick else (400, 16, [0.025, 0.05, 0.1])
    means, errors = [], []
    for spread in spreads:
        kappas = [decay_per_bead(_disordered_striker(n, spread, seed)[1].data.force_max
                                 .values) for seed in range(seeds)]
        means.append(float(np.mean(kappas)))
        errors.append(float(np.std(kappas, ddof=1) / math.sqrt(seeds)))  # seeds independent
    slope, cov = np.polyfit(np.log(spreads), np.log(means), 1, w=np.array(means) /
                            np.array(errors), cov="unscaled")
    exponent, exponent_error = float(slope[0]), float(math.sqrt(cov[0, 0]))
    # the dynamics of one disordered chain, by an independent solver
    m = 60
    cfg, res = _disordered_striker(m, spreads[-1], 0, record=False, per_tau=200)
    _, difference = striker_by_solve_ivp(res, cfg.chain.law.prefactor, 0.1)
    rows = ", ".join(f"{s:g}: {k:.3g} +- {e:.2g}" for s, k, e in zip(spreads, means, errors,
                                                                     strict=True))
    return Case("disorder", "Mass disorder: the pulse decays; one chain against solve_ivp",
                f"max |v_i - v_i,ivp| / v at the end of a {m}-bead chain of masses uniform "
                f"in [1 - s, 1 + s] m (s = {spreads[-1]:g}, seed 0; RK4, dt = tau/200)",
                "independent solver: solve_ivp (DOP853, rtol 1e-12) of the same masses",
                0.0, difference, 1e-7,
                note=f"the mean decay per bead kappa of the leading pulse's peak contact "
                     f"force over {seeds} seeds of {n} beads (+- the standard error over "
                     f"the independent seeds): {rows}. kappa grows as s^p with p = "
                     f"{exponent:.3f} +- {exponent_error:.3f} (a weighted fit of log kappa on "
                     "log s), steeper than the s^2 of the variance drawn beside it (RK4, "
                     "dt = tau/50, for the ensemble)",
                xlabel="spread $s$", ylabel="decay per bead $\\kappa$", log=True, logx=True,
                curves=[("granchain (mean over seeds)", spreads, means, "o-"),
                        ("slope 2", spreads, means[-1] * (np.array(spreads) / spreads[-1])
                         ** 2, "--")])


def _convergence(dts, errors, design: int):
    """The observed order (the slope of log error on log dt) and a convergence figure's
    curves: the errors, and a line of the ``design`` order through the last of them."""
    order = float(np.polyfit(np.log(dts), np.log(errors), 1)[0])
    line = errors[-1] * (np.array(dts) / dts[-1]) ** design
    return order, [("granchain", dts, errors, "o-"), (f"order {design}", dts, line, "--")]


def case_energy_balance_order(quick: bool) -> Case:
    """With dissipation, E + D converges at RK4's order, on a loaded chain whose contacts
    stay closed (no contact event: the motion is smooth).

    Args:
        quick: the shorter case of ``granchain validate --quick``.

    Returns:
        The :class:`Case`, with what was compared, the numbers and whether it passed.
    """
    dts = [1.6e-7, 8e-8, 4e-8] if quick else [1.6e-7, 8e-8, 4e-8, 2e-8]
    errors = []
    for dt in dts:
        _, res = _simulate({"chain": {"n": 30, **STEEL}, "contact": {**HERTZ,
                                                                     "viscous": 1e-6},
                            "boundary": {"precompression": 10.0},
                            "excitation": {"kind": "velocity", "beads": [0],
                                           "velocity": 1e-3},
                            "run": {"t_end": 4e-4, "dt": dt, "integrator": "rk4",
                                    "sample_every": 1.6e-7, "sensors": [0]}})
        errors.append(float(res.data.energy_balance_error.max()))
    order, curves = _convergence(dts, errors, 4)
    steps = ", ".join(f"{dt:g}" for dt in dts)
    return Case("energy_balance_order", "Dissipation: the energy balance converges at the "
                "integrator's order",
                f"observed order of max |E + D - E(0)| / E(0) over dt = {steps} s (a loaded "
                "Kuwabara-Kono chain whose contacts stay closed, RK4)",
                "RK4's order, 4: D is the trapezoid of the dissipated power with its "
                "Euler-Maclaurin end correction, fourth order where the power is smooth",
                4.0, order, 0.25,
                note=f"errors {', '.join(f'{x:.3g}' for x in errors)}. Measured on the same "
                     "chain (benchmarks/energy_balance.py): Verlet converges at order 1 "
                     "(its dissipative force reads velocities half a step old), Gear5 at "
                     "4 to 5 until rounding (6e-14 at dt = 2e-8 s). Where contacts open "
                     "and close "
                     "the order falls: about 1.5 for Kuwabara-Kono (its force has a "
                     "square-root onset), 1 for a dashpot (its force jumps)",
                xlabel="$dt$ [s]", ylabel="max balance error", log=True, logx=True,
                curves=curves)


def case_events_exact(quick: bool) -> Case:
    """The events integrator converges at order 8 to the exact motion of a short
    no-tension chain, switch for switch.

    Args:
        quick: the shorter case of ``granchain validate --quick``.

    Returns:
        The :class:`Case`, with what was compared, the numbers and whether it passed.
    """
    from .config import Chain
    from .reference import exact_bilinear_chain

    n, t_end = 10, 2e-4  # omega t_end ~ 20: a dozen switches
    c = Chain(n=n)
    u0 = np.zeros(n)
    u0[0] = c.delta0
    u_exact, v_exact, events = exact_bilinear_chain(np.full(n - 1, c.stiffness),
                                                    np.full(n, c.mass), u0, np.zeros(n),
                                                    t_end, lo=1)
    dts = [4e-6, 2e-6] if quick else [4e-6, 2e-6, 1e-6]
    errors, same = [], True
    for dt in dts:
        _, res = _simulate({"chain": {"n": n}, "run": {"t_end": t_end, "dt": dt,
                                                       "integrator": "events",
                                                       "sample_every": 2e-5,
                                                       "snapshots": [t_end]}})
        d = res.data
        errors.append(float(np.abs(d.u.values[-1] - u_exact).max() / c.delta0))
        same &= [(int(j), int(to)) for j, to in zip(d.event_contact.values,
                                                    d.event_to.values, strict=True)] \
            == [(j, to) for _, j, to in events]
    order, curves = _convergence(dts, errors, 8)
    return Case("events_exact", "Contact events located: order 8 against the exact motion",
                f"observed order of max |u_i - u_i,exact| / delta0 at t = {t_end:g} s over "
                f"dt = {', '.join(f'{dt:g}' for dt in dts)} s (events integrator; {n} beads "
                "of the paper's no-tension chain, bead 0 held displaced)",
                "exact: matrix exponentials of the linear motion between switches, each "
                "switch a root of the exact overlaps (reference.exact_bilinear_chain)",
                8.0, order if same else math.inf, 0.8,
                note=f"{len(events)} switches, the same contacts in the same order at "
                     f"every dt: {same}; errors {', '.join(f'{x:.3g}' for x in errors)}. "
                     "The fixed-step integrators converge at about order 2 on no-tension "
                     "chains (the force's kinks at the switches; reproduce's integrator "
                     "study)",
                xlabel="$dt$ [s]", ylabel="max error / $\\delta_0$", log=True, logx=True,
                curves=curves)


#: every case, in the order of the page
CASES = (case_toda, case_harmonic_chain, case_no_tension_lammps, case_nesterenko,
         case_hertz_symmetry, case_dimer_band_edges, case_unequal_spheres, case_tapered,
         case_decorated, case_heavy_striker, case_disorder, case_dashpot_force,
         case_dashpot_overlap, case_kuwabara_kono, case_kuwabara_kono_one_fifth,
         case_energy_balance_order, case_events_exact)

#: cases that run the kernels of an earlier one: on a pool they run after it, in its
#: process, which has them compiled already
SAME_KERNELS_AS = {"case_hertz_symmetry": "case_nesterenko",
                   "case_heavy_striker": "case_nesterenko",
                   "case_disorder": "case_nesterenko",
                   "case_tapered": "case_unequal_spheres",
                   "case_decorated": "case_unequal_spheres",
                   "case_dashpot_overlap": "case_dashpot_force",
                   "case_kuwabara_kono_one_fifth": "case_kuwabara_kono"}


def _figure_png(case: Case) -> bytes:
    from .figures.common import new, style

    with style():
        fig, ax = new(5.0, 3.2)
        for label, x, y, fmt in case.curves:
            ax.plot(x, y, fmt, label=label, ms=3)
        if case.log:
            ax.set_yscale("log")
        if case.logx:
            ax.set_xscale("log")
        if case.xlim is not None:
            ax.set_xlim(*case.xlim)
        if case.ylim is not None:
            ax.set_ylim(*case.ylim)
            ax.ticklabel_format(axis="y", useOffset=False)
        ax.set_xlabel(case.xlabel)
        ax.set_ylabel(case.ylabel)
        ax.set_title(case.title, fontsize=9)
        if case.curves:
            ax.legend(loc="best", fontsize=8)
        buffer = io.BytesIO()
        fig.savefig(buffer, format="png", dpi=110)
    return buffer.getvalue()


def _report(cases: list[Case], quick: bool, pngs: dict[str, bytes]) -> str:
    def number(x):
        return f"{x:.10g}"

    rows = "\n".join(
        f"<tr class='{'pass' if c.passed else 'fail'}'><td><a href='#{c.name}'>{c.name}"
        f"</a></td><td>{html.escape(c.quantity)}</td><td>{number(c.expected)}</td>"
        f"<td>{number(c.ours)}</td><td>{abs(c.ours - c.expected):.3g}</td>"
        f"<td>{c.tolerance:.3g}</td><td>{html.escape(c.unit)}</td>"
        f"<td>{'pass' if c.passed else 'FAIL'}</td></tr>" for c in cases)
    sections = "\n".join(
        f"<section id='{c.name}'><h2>{html.escape(c.title)}</h2>"
        f"<p><b>Compared:</b> {html.escape(c.quantity)}.<br><b>Expected:</b> "
        f"{number(c.expected)} {html.escape(c.unit)}, from {html.escape(c.reference)}."
        f"<br><b>granchain:</b> {number(c.ours)} {html.escape(c.unit)}; difference "
        f"{c.ours - c.expected:.3g}, tolerance {c.tolerance:.3g}: "
        f"<b>{'pass' if c.passed else 'FAIL'}</b>. {html.escape(c.note)} "
        f"({c.seconds:.1f} s)</p>"
        f"<img alt='{c.name}' src='data:image/png;base64,"
        f"{base64.b64encode(pngs[c.name]).decode()}'></section>" for c in cases)
    passed = sum(c.passed for c in cases)
    return f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>granchain verification</title>
<style>body {{ font-family: sans-serif; max-width: 60em; margin: 2em auto; line-height: 1.4;
padding: 0 1em; }} table {{ border-collapse: collapse; font-size: 0.85em; }}
td, th {{ border: 1px solid #ccc; padding: 0.2em 0.4em; vertical-align: top; }}
tr.fail td {{ background: #fdd; }} img {{ max-width: 100%; }}</style></head><body>
<h1>granchain {__version__}: verification{' (quick)' if quick else ''}</h1>
<p>{passed} of {len(cases)} cases pass. Each compares a number granchain computes with one
computed without it: a closed form, a published value or scipy's solve_ivp at tight
tolerance. The tolerance is absolute, in the quantity's unit, and each section says where
it comes from. SI units throughout.</p>
<table><tr><th>case</th><th>compared</th><th>expected</th><th>granchain</th>
<th>|difference|</th><th>tolerance</th><th>unit</th><th></th></tr>
{rows}</table>
{sections}
</body></html>
"""


def check_out_dir(out: Path, force: bool) -> None:
    """The folder may be new, empty, a previous validation's (its marker file), or
    anything with ``force``; otherwise a one-line ConfigError (nothing is written).

    Args:
        out: the folder.
        force: whether the user said ``--force``.
    """
    if out.exists() and not out.is_dir():
        raise ConfigError(f"--out '{out}' is a file, not a folder")
    if out.is_dir() and any(out.iterdir()) and not (out / MARKER).exists() and not force:
        raise ConfigError(f"'{out}' holds files that are not a granchain validation; choose "
                          "another --out or pass --force")


def _savez(path, labels, arrays) -> None:
    with open(path, "wb") as f:  # a file object: np.savez would add .npz to a name
        np.savez(f, labels=labels, **arrays)


def _timed_cases(makes, quick: bool) -> list[Case]:
    """``make(quick)`` of each case function in turn, with the seconds each took."""
    done = []
    for make in makes:
        t0 = time.perf_counter()
        case = make(quick)
        case.seconds = time.perf_counter() - t0
        done.append(case)
    return done


def _tasks(cases) -> list[list[int]]:
    """The cases' indices in tasks: each case alone, or after the case whose kernels it
    runs (:data:`SAME_KERNELS_AS`), in that case's task."""
    index = {getattr(make, "__name__", ""): i for i, make in enumerate(cases)}
    tasks: dict[int, list[int]] = {}
    for i, make in enumerate(cases):
        lead = index.get(SAME_KERNELS_AS.get(getattr(make, "__name__", ""), ""))
        tasks.setdefault(lead if lead is not None and lead < i else i, []).append(i)
    return list(tasks.values())


def _each_case(cases, quick: bool, workers: int):
    """(index, case) of each case function as it finishes: in this process, or on a pool
    of ``workers`` processes (the cases are independent; each compiles its own kernels,
    so a cold run is mostly compiling, side by side)."""
    if workers <= 1 or len(cases) <= 1:
        for i, make in enumerate(cases):
            yield i, _timed_cases([make], quick)[0]
        return
    from concurrent.futures import as_completed

    from ._pool import process_pool

    with process_pool(workers) as pool:
        futures = {pool.submit(_timed_cases, [cases[i] for i in task], quick): task
                   for task in _tasks(cases)}
        for fut in as_completed(futures):
            yield from zip(futures[fut], fut.result(), strict=True)


def run_validation(out: str | Path, *, quick: bool = False, force: bool = False,
                   cases=None, log=print, workers: int = 2) -> list[Case]:
    """Run the verification cases and write their page.

    Args:
        out: the folder: report.html, summary.json, each case's curves in data/.
        quick: the shorter cases.
        force: whether a folder of other files may be written into.
        cases: the case functions to run (default :data:`CASES`).
        log: where each verdict is printed, as each case finishes.
        workers: the processes that run the cases (1: this one), at most the CPUs.

    Returns:
        The cases in their order, each passed or not.
    """
    import os

    from ._pool import check_workers
    from .files import atomic_write

    cases = CASES if cases is None else cases
    check_workers(workers)
    out = Path(out)
    check_out_dir(out, force)
    out.mkdir(parents=True, exist_ok=True)
    (out / MARKER).write_text("written by granchain validate\n")
    (out / "data").mkdir(exist_ok=True)
    workers = min(workers, len(cases), os.cpu_count() or 1)
    by_index: dict[int, Case] = {}
    pngs: dict[str, bytes] = {}
    for i, case in _each_case(cases, quick, workers):
        by_index[i] = case
        pngs[case.name] = _figure_png(case)
        arrays = {}
        for k, (_label, x, y, _) in enumerate(case.curves):
            arrays[f"x{k}"], arrays[f"y{k}"] = np.asarray(x, float), np.asarray(y, float)
        labels = np.array([c[0] for c in case.curves])
        atomic_write(out / "data" / f"{case.name}.npz",
                     lambda tmp, arrays=arrays, labels=labels: _savez(tmp, labels, arrays))
        log(f"[{len(by_index)}/{len(cases)}] {'pass' if case.passed else 'FAIL'}  "
            f"{case.name}: ours {case.ours:.10g}, expected {case.expected:.10g} "
            f"(tolerance {case.tolerance:.3g}{'' if case.unit == '1' else ' ' + case.unit}; "
            f"{case.seconds:.1f} s)")
    done = [by_index[i] for i in range(len(cases))]
    summary = {"granchain_version": __version__, "quick": quick,
               "passed": sum(c.passed for c in done), "cases": len(done),
               "results": {c.name: c.summary() for c in done}}
    atomic_write(out / "summary.json", lambda tmp: Path(tmp).write_text(
        json.dumps(summary, indent=2, default=float)))
    atomic_write(out / "report.html", lambda tmp: Path(tmp).write_text(
        _report(done, quick, pngs)))
    return done
