"""Every contact law: its compiled form against its numpy twin, force = dE/d(delta), no
attraction for the laws that only push, the well-conditioned energy of a loaded contact
against 50-digit arithmetic, and the chain's ends (walls, loads)."""

import math
from decimal import Decimal, localcontext

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from granchain._kernels import laws as kl
from granchain.contact import (
    LAWS,
    BilinearContact,
    FputContact,
    HertzContact,
    PowerContact,
    TodaContact,
    hertz_prefactor,
)

# laws with parameters of the size a user gives (SI), and the overlaps they see [m]
CASES = {
    "bilinear": (BilinearContact(1e7, 0.3), 1e-3),
    "no-tension": (BilinearContact(1e7, 0.0), 1e-3),
    "power p=1": (PowerContact(1e7, 1.0), 1e-3),
    "power p=1.2": (PowerContact(3e8, 1.2), 1e-4),
    "power p=2.5": (PowerContact(1e13, 2.5), 1e-4),
    "hertz": (HertzContact.from_materials(2e11, 0.3, 5e-3), 1e-4),
    "toda": (TodaContact(2.0, 3e3), 1e-3),
    "fput": (FputContact(1e7, 2e9, 3e11), 1e-3),
}


def test_every_registered_law_is_covered():
    covered = {type(law) for law, _ in CASES.values()}
    assert set(LAWS.values()) <= covered


@pytest.mark.parametrize("name", CASES)
def test_the_compiled_law_equals_its_numpy_twin(name):
    law, scale = CASES[name]
    k = law.kernel_law()
    deltas = np.linspace(-scale, scale, 41)
    for d in deltas:
        assert kl.force_of(k, d) == pytest.approx(float(law.force(d)), rel=1e-14, abs=1e-300)
        assert kl.energy_of(k, d) == pytest.approx(float(law.energy(d)), rel=1e-13,
                                                   abs=1e-300)


@pytest.mark.parametrize("name", CASES)
@settings(max_examples=60, deadline=None)
@given(x=st.floats(-1.0, 1.0))
def test_force_is_the_derivative_of_energy(name, x):
    law, scale = CASES[name]
    d = x * scale
    h = 1e-5 * scale
    assume(abs(d) > 2 * h)  # not across the kink at delta = 0
    numeric = (law.energy(d + h) - law.energy(d - h)) / (2 * h)
    # central difference: error ~ h^2 E''' (and the kink of the bilinear law at 0)
    assert float(numeric) == pytest.approx(float(law.force(d)), rel=1e-6,
                                           abs=1e-6 * float(abs(law.force(scale))) + 1e-300)


@pytest.mark.parametrize("name", CASES)
def test_stiffness_is_the_derivative_of_force(name):
    law, scale = CASES[name]
    for d in np.linspace(-0.9, 0.9, 19) * scale:
        if d == 0.0:
            continue
        h = 1e-6 * scale
        numeric = (law.force(d + h) - law.force(d - h)) / (2 * h)
        assert float(law.stiffness_at(d, 1.0)) == pytest.approx(float(numeric), rel=1e-5,
                                                                abs=1e-9 * law.stiffness_bound(
                                                                    -scale, scale))


@pytest.mark.parametrize("name", [n for n, (law, _) in CASES.items() if law.pushes_only])
@settings(max_examples=60, deadline=None)
@given(x=st.floats(-1e3, 1e3))
def test_laws_that_only_push_never_pull(name, x):
    law, scale = CASES[name]
    f = kl.force_of(law.kernel_law(), x * scale)
    assert f >= 0.0
    if x <= 0.0:
        assert f == 0.0


def _decimal_energy(law, x: Decimal) -> Decimal:
    """The law's energy in 50-digit decimal arithmetic (the oracle of the loaded form)."""
    if isinstance(law, PowerContact):
        p1 = Decimal(law.exponent) + 1
        return Decimal(law.prefactor) * max(x, Decimal(0)) ** p1 / p1 if x > 0 else Decimal(0)
    if isinstance(law, TodaContact):
        a, b = Decimal(law.a), Decimal(law.b)
        return a / b * ((b * x).exp() - 1 - b * x)
    if isinstance(law, FputContact):
        k, al, be = (Decimal(v) for v in (law.stiffness, law.alpha, law.beta))
        return k * x * x / 2 - al * x**3 / 3 + be * x**4 / 4
    k, r = Decimal(law.stiffness), Decimal(law.traction_ratio)
    return k * x * x / 2 if x > 0 else r * k * x * x / 2


@pytest.mark.parametrize("name", CASES)
@pytest.mark.parametrize("ratio", [1e-9, -3e-7, 2e-4, -5e-3, 0.3, -0.7, -2.0])
def test_the_energy_of_a_loaded_contact_keeps_its_digits(name, ratio):
    # E(ds + d) - E(ds) - F(ds) d for a wave 1e-9 of the static overlap: the plain
    # difference would keep no digit of it
    law, scale = CASES[name]
    static = 0.5 * scale
    delta = ratio * static
    with localcontext() as ctx:
        ctx.prec = 50
        s, d = Decimal(static), Decimal(delta)
        h = Decimal(static) * Decimal("1e-20")
        force = (_decimal_energy(law, s + h) - _decimal_energy(law, s - h)) / (2 * h)
        exact = float(_decimal_energy(law, s + d) - _decimal_energy(law, s) - force * d)
    got = kl.excess_of(law.kernel_law(), delta, static)
    assert got == pytest.approx(exact, rel=1e-12, abs=1e-300)


def test_hertz_prefactor_of_equal_spheres_and_of_a_sphere_on_a_wall():
    young, nu, r = 2e11, 0.3, 5e-3
    e_star = young / (2 * (1 - nu**2))
    assert hertz_prefactor(young, nu, r, r) == pytest.approx(4 / 3 * e_star * math.sqrt(r / 2),
                                                             rel=1e-15)
    wall = HertzContact.from_materials(young, nu, r).against_wall(r)
    assert wall.prefactor == pytest.approx(4 / 3 * young / (1 - nu**2) / 2 * math.sqrt(r),
                                           rel=1e-15)
    assert HertzContact.from_materials(young, nu, r).kernel_law() == kl.HertzLaw(
        hertz_prefactor(young, nu, r, r))


@pytest.mark.parametrize("name", CASES)
def test_the_overlap_at_an_energy_inverts_the_energy(name):
    law, scale = CASES[name]
    target = float(law.energy(0.5 * scale))
    found = law.overlap_at_energy(target)
    assert float(law.energy(found)) == pytest.approx(target, rel=1e-9)
