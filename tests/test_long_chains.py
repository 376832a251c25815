"""A long chain struck at one end: the set-up and the snapshots go only as far as the
disturbance, and give what passes over the whole chain give.

The shortcuts rest on one fact each, checked here against the whole arrays: what an
excitation says of its initial state's extent, what uniform beads say of their ranges,
one Hertz factor for equal radii, and that beads beyond the disturbance hold u = v = 0
exactly (the snapshots against the state and the numpy velocities of every bead)."""

import numpy as np
import pytest

import granchain as gc
from granchain import reference
from granchain.config import Run
from granchain.contact import HertzContact
from granchain.integrate import Simulation
from granchain.model import (
    Beads,
    Boundary,
    ChainModel,
    ForcePulse,
    InitialState,
    Striker,
    VelocityKick,
    WallDisplacement,
)

R, RHO = 4.76e-3, 7850.0
HERTZ = {"law": "hertz", "young": 2.0e11, "poisson": 0.30}


def scanned_extent(u0, v0) -> int:
    moving = [i for i in range(u0.size) if u0[i] != 0.0 or v0[i] != 0.0]
    return moving[-1] + 1 if moving else 0


@pytest.mark.parametrize("excitation", [
    WallDisplacement(1e-5), WallDisplacement(0.0), Striker(1.0), Striker(0.5, mass=1e-2),
    VelocityKick((3, 7), 0.1), VelocityKick((-1,), 0.1), ForcePulse(1.0, 1e-5)])
def test_an_excitations_extent_holds_its_initial_state(excitation):
    beads = excitation.beads(Beads.uniform(40, R, RHO))
    u0, v0 = excitation.initial_state(beads)
    extent = excitation.extent(beads)
    if extent is None:  # (a bead counted from the end: the model scans)
        left = "held" if isinstance(excitation, WallDisplacement) else "free"
        model = ChainModel(beads, HertzContact.from_materials(2e11, 0.3, R),
                           left=Boundary(left), excitation=excitation)
        assert model.initial_extent == scanned_extent(u0, v0)
        return
    assert extent >= scanned_extent(u0, v0)
    assert not u0[extent:].any() and not v0[extent:].any()


def test_a_users_state_is_scanned_for_its_extent():
    u0, v0 = np.zeros(50), np.zeros(50)
    u0[:12] = 1e-9
    v0[17] = -1e-3
    model = ChainModel(Beads.uniform(50, R, RHO), HertzContact.from_materials(2e11, 0.3, R),
                       left=Boundary("free"), excitation=InitialState(u0, v0))
    assert model.initial_extent == 18
    u, v = model.initial_state()
    assert not (u.flags.writeable or v.flags.writeable)  # made once, shared: read-only


def test_uniform_beads_know_what_a_pass_over_them_finds():
    uniform = Beads.uniform(30, R, RHO)
    scanned = Beads(np.array(uniform.masses), np.array(uniform.radii))
    assert uniform.masses.strides == (0,)  # one number, whatever n
    for name in ("mass_range", "radius_range", "equal_beyond_first"):
        assert getattr(uniform, name) == getattr(scanned, name)
    np.testing.assert_array_equal(uniform.rest_positions(), scanned.rest_positions())
    np.testing.assert_array_equal(uniform.rest_positions(),
                                  (2.0 * np.arange(30) + 1.0) * R)
    struck = Striker(1.0, mass=1e-2).beads(uniform)
    assert struck.equal_beyond_first and struck.mass_range == (uniform.masses[0], 1e-2)
    dimer = Beads(np.tile([1.0, 2.0], 15), np.full(30, R))
    assert not dimer.equal_beyond_first


def test_equal_beads_of_another_radius_get_the_pairwise_hertz_factor_everywhere():
    law = HertzContact.from_materials(2e11, 0.3, R)
    radius = 0.7 * R
    beads = Beads(np.full(20, 1e-3), np.full(20, radius))  # not Beads.uniform: scanned
    scales = ChainModel(beads, law).scales
    pairwise = law.scale_between(np.full(19, radius), np.full(19, radius))
    np.testing.assert_array_equal(scales, pairwise)
    assert ChainModel(Beads(np.full(20, 1e-3), np.full(20, R)), law).scales is None


@pytest.mark.parametrize("window", [True, False])
def test_snapshots_written_to_the_disturbance_hold_every_bead(window):
    chain = gc.Chain(n=3000, radius=R, density=RHO, contact=HERTZ,
                     excitation={"kind": "striker", "velocity": 1.0})
    run = Run(t_end=2e-4, dt=2e-8, integrator="verlet", sample_every=1e-6,
              snapshots=[1e-4, 2e-4], window=window)
    sim = Simulation(chain, run)
    sim.advance()
    data = sim.result().data
    assert sim.active < 1000  # the wave is far from the end: most beads never moved
    np.testing.assert_array_equal(data.u.values[-1], sim.y[0])
    v = reference.verlet_velocity(run.dt, sim.model.law, sim.y, sim.inv_mass, sim.lo)
    # (the window's beads below its threshold move a little: the kernel's velocities go
    # two reaches beyond them, and from there the numpy velocities are exactly 0)
    assert not v[sim.active + 2 * sim.spec.kernel.REACH + 2:].any()
    np.testing.assert_allclose(data.v.values[-1], v, rtol=0, atol=1e-12 * np.abs(v).max())
