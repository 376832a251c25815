"""Dissipative contacts: a dashpot and Kuwabara-Kono viscoelastic Hertz.

The closed forms of two colliding beads under both rules of when a contact ends, the
Kuwabara-Kono collision against solve_ivp, its v^(1/5) law and the energy balance's order
are cases of `granchain validate` (tests/test_validate.py runs them); here: Gear5 and
Verlet against the closed form, a chain's energy balance and its resumption, the compiled
law, and bad input."""

import math

import numpy as np
import pytest

from granchain import validate
from granchain._kernels import laws as kl
from granchain.config import config_from_dict
from granchain.errors import ConfigError
from granchain.integrate import run_simulation

K, C, V = 1e7, 20.0, 1.0  # [N/m], [N s/m], [m/s]


def two_beads(contact, integrator, dt, t_end=2e-4, velocity=V, chain=None):
    cfg = config_from_dict({
        "chain": {"n": 2, "stiffness": K, **(chain or {})}, "contact": contact,
        "excitation": {"kind": "striker", "velocity": velocity},
        "run": {"t_end": t_end, "dt": dt, "integrator": integrator, "sample_every": 1e-6,
                "snapshots": [t_end]}})
    result = run_simulation(cfg.chain, cfg.run)
    assert result.status == "completed", result.message
    v = result.data.v.values[-1]
    return result, (v[1] - v[0]) / velocity, cfg.chain.mass


def spring_dashpot_restitution(mass, rule):
    """The closed form (granchain.validate's oracle, which uses no simulation code)."""
    return validate.spring_dashpot_restitution(K, C, mass, rule, V)


def test_a_dashpot_whose_contact_ends_with_its_force_restitutes_as_its_closed_form():
    # (RK4's, the textbook rule's and Kuwabara-Kono's: granchain validate, whose quick
    # page tests/test_validate.py runs; here Gear5, whose predicted velocities it checks)
    result, e, mass = two_beads({"damping": C}, "gear5", 1e-8)
    exact = spring_dashpot_restitution(mass, "force")
    assert e == pytest.approx(exact, abs=2e-7)
    assert e > spring_dashpot_restitution(mass, "overlap")  # it never pulls: less is lost
    # the energy balance: what the beads lost is what the dashpot took
    lost = 0.5 * mass * V**2 * (1.0 - (1.0 + e**2) / 2.0)
    assert float(result.data.dissipated[-1]) == pytest.approx(lost, rel=1e-6)
    assert float(result.data.energy_balance_error.max()) < 1e-6


def test_verlet_is_first_order_in_the_dissipation():
    _, coarse, mass = two_beads({"damping": C}, "verlet", 2e-8)
    _, fine, _ = two_beads({"damping": C}, "verlet", 1e-8)
    exact = spring_dashpot_restitution(mass, "force")
    assert abs(fine - exact) < 1e-3
    assert abs(coarse - exact) / abs(fine - exact) == pytest.approx(2.0, rel=0.2)


# -- Kuwabara and Kono's viscoelastic Hertz

STEEL = {"radius": 5e-3, "density": 7850.0}
KK = {"law": "hertz", "young": 2e11, "poisson": 0.3, "viscous": 2e-6}


# -- a chain


def test_a_dissipative_chain_balances_its_energy_and_resumes_to_the_bit(
        interrupt_and_resume):
    cfg = config_from_dict({
        "chain": {"n": 40, **STEEL}, "contact": {**KK, "damping": 0.5},
        "excitation": {"kind": "striker", "velocity": 0.5},
        "boundary": {"precompression": 2.0},
        "run": {"t_end": 6e-4, "dt": 1e-8, "integrator": "rk4", "sample_every": 2e-6,
                "sensors": [10]}})
    whole = run_simulation(cfg.chain, cfg.run)
    assert whole.status == "completed"
    d = whole.data.dissipated.values
    assert d[0] == 0.0 and np.all(np.diff(d) >= 0.0) and d[-1] > 0.05 * whole.data.energy[0]
    assert float(whole.data.energy_balance_error.max()) < 1e-6
    # the energy the chain still holds and what it dissipated add up to what it was given
    total = whole.data.energy.values + d
    assert np.allclose(total, total[0], rtol=1e-6)
    # interrupted halfway and resumed: the same bits, the dissipated energy included
    resumed = interrupt_and_resume(cfg.chain, cfg.run, 0.5)
    resumed.advance()
    again = resumed.result()
    for name in ("dissipated", "energy", "energy_balance_error", "contact_force", "u", "v"):
        assert np.array_equal(again.data[name].values, whole.data[name].values), name


def test_the_compiled_damped_law_is_its_definition():
    law = kl.Damped(kl.HertzLaw(1e10), 3.0, 1e-6, 0.0)
    v = np.array([0.2, -0.1])
    rated = kl.Rated(law, v, 1.0)
    for delta in (1e-7, 4e-6):
        rate = 0.3
        elastic = 1e10 * delta**1.5
        dashpot = 3.0 + 1e-6 * 1.5e10 * math.sqrt(delta)
        assert kl.force_at_of(rated, 0, delta) == pytest.approx(
            max(elastic + dashpot * rate, 0.0), rel=1e-14)
    assert kl.force_at_of(rated, 0, -1e-7) == 0.0  # apart: nothing
    assert kl.force_at_of(law, 0, 1e-6) == pytest.approx(1e10 * 1e-9, rel=1e-14)  # no rates


@pytest.mark.parametrize("data, words", [
    ({"contact": {"law": "toda", "a": 1.0, "b": 1.0, "damping": 1.0}}, "only pushes"),
    ({"chain": {"traction_ratio": 0.5}, "contact": {"damping": 1.0}}, "only pushes"),
    ({"contact": {"damping": 1.0}, "boundary": {"right": "wall"}}, "against a wall"),
    ({"contact": {"damping": -1.0}}, "contact.damping = -1.0"),
    ({"contact": {"end_of_contact": "never"}}, "contact.end_of_contact = 'never'"),
])
def test_bad_dissipation_is_one_line(data, words):
    with pytest.raises(ConfigError, match=words) as err:
        config_from_dict(data)
    assert "\n" not in str(err.value)
