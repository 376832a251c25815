"""The simulator against closed-form solutions and conservation laws."""

import math

import numpy as np
import pytest
from scipy.stats import linregress

import granchain as gc
from granchain.analysis import harmonic_chain_displacements


def exact(chain, times):
    return harmonic_chain_displacements(chain.n, chain.stiffness, chain.mass, chain.delta0,
                                        times)


@pytest.mark.parametrize("n", [10, 50, 200])
def test_harmonic_chain_matches_normal_modes_gear5(n):
    chain = gc.Chain(n=n, traction_ratio=1.0)
    times = [1e-5, 2.5e-4, 1e-3]
    res = gc.simulate(chain, t_end=1e-3, dt=1e-8, integrator="gear5", snapshots=times)
    err = np.abs(res.data.u.values - exact(chain, times)).max()
    assert err < 1e-8 * chain.delta0


@pytest.mark.parametrize("integrator,tol", [("verlet", 1e-4), ("rk4", 1e-8)])
def test_harmonic_chain_other_integrators(integrator, tol):
    chain = gc.Chain(n=50, traction_ratio=1.0)
    res = gc.simulate(chain, t_end=5e-4, dt=1e-8, integrator=integrator, snapshots=[5e-4])
    assert np.abs(res.data.u.values - exact(chain, [5e-4])).max() < tol * chain.delta0


@pytest.mark.parametrize("integrator", ["verlet", "rk4", "gear5"])
def test_two_beads_collide_through_a_linear_spring(integrator):
    # Bead 0 hits bead 1 at speed V: the spring is compressed for half a period of the
    # relative motion, pi sqrt(m / (2k)); equal masses then exchange their velocities.
    chain = gc.Chain(n=2, delta0=0.0, left_end="free")
    V, dt = 1.0, 1e-9
    t_contact = math.pi * math.sqrt(chain.mass / (2 * chain.stiffness))
    t_end = 3.4e-5  # ~1.5 contact times
    res = gc.simulate(chain, initial=([0.0, 0.0], [V, 0.0]), t_end=t_end, dt=dt,
                      integrator=integrator, snapshots=[t_end], sample_every=dt,
                      record_contacts=True, contacts_every=dt, contacts_first=1)
    closed = res.data.contact.values[:, 0]
    assert closed[0] == 1 and closed[-1] == 0
    assert np.all(np.diff(closed) <= 0)  # one contact, then apart for good
    measured = closed.sum() * dt + dt  # compressed from t=0 until the last closed sample
    assert abs(measured - t_contact) <= 2 * dt
    v0, v1 = res.data.v.values[-1]
    assert abs(v0) < 1e-6 * V and abs(v1 - V) < 1e-6 * V


def convergence_error(integrator, dt):
    chain = gc.Chain(n=20, traction_ratio=1.0)
    t_end = 1e-3
    res = gc.simulate(chain, t_end=t_end, dt=dt, integrator=integrator, snapshots=[t_end],
                      sample_every=8e-6)
    return np.abs(res.data.u.values[0] - exact(chain, t_end)).max()


@pytest.mark.parametrize("integrator,dts,expected", [
    ("verlet", [2e-7, 1e-7, 5e-8, 2.5e-8], (1.9, 2.1)),
    ("rk4", [1e-6, 5e-7, 2.5e-7, 1.25e-7], (3.8, 4.2)),
    ("gear5", [1e-6, 5e-7, 2.5e-7, 1.25e-7], (3.9, 6.5)),
])
def test_order_of_convergence_on_the_harmonic_chain(integrator, dts, expected):
    errors = [convergence_error(integrator, dt) for dt in dts]
    slope = linregress(np.log(dts), np.log(errors)).slope
    assert expected[0] < slope < expected[1], (slope, errors)


def test_no_tension_chain_never_pulls_and_bead0_never_moves():
    chain = gc.Chain(n=300)
    times = list(np.linspace(1e-4, 2e-3, 8))
    res = gc.simulate(chain, t_end=2e-3, snapshots=times)
    u = res.data.u.values
    assert np.all(u[:, 0] == chain.delta0) and np.all(res.data.v.values[:, 0] == 0.0)
    delta = u[:, :-1] - u[:, 1:]
    assert (delta < 0).sum() > 100  # beads do separate behind the front...
    force = chain.law.force(delta)
    assert np.all(force[delta < 0] == 0.0) and np.all(force >= 0.0)  # ...and never pull


@pytest.mark.parametrize("integrator", ["verlet", "rk4", "gear5"])
def test_energy_error_of_the_papers_case(integrator):
    res = gc.simulate(gc.Chain(), t_end=1e-3, dt=1e-8, integrator=integrator, snapshots=[])
    assert res.status == "completed"
    assert float(res.data.energy_error.max()) < 1e-6
    assert float(res.data.energy[0]) == pytest.approx(0.5 * 1e7 * 5e-4**2, rel=1e-15)


@pytest.mark.parametrize("stiffness", [1e6, 1e7, 1e8])
def test_front_moves_at_the_sound_speed(stiffness):
    chain = gc.Chain(n=800, stiffness=stiffness)
    dt = 1e-8 * math.sqrt(1e7 / stiffness)  # the same resolution of each oscillation
    t_end = round(650 * 2 * chain.radius / chain.sound_speed / dt) * dt
    res = gc.simulate(chain, t_end=t_end, dt=dt, sample_every=2 * dt, snapshots=[],
                      integrator="verlet")
    idx, t = res.data.front_index.values, res.data.t.values
    t300, t600 = t[np.argmax(idx >= 300)], t[np.argmax(idx >= 600)]
    speed = 300 * 2 * chain.radius / (t600 - t300)
    assert abs(speed / chain.sound_speed - 1) < 0.01, speed


def test_subnormal_flushing_is_a_rounding_level_perturbation():
    # Behind the front the no-tension chain amplifies last-bit differences (1e5 to 1e6
    # within 1.5 ms: the largest difference over beads ranges over 1e-14 to 1.2e-13 m for
    # changes of delta0 by one to four ulps), so "no change" is judged against a run whose
    # delta0 differs by one ulp.
    chain = gc.Chain(n=600)
    kw = dict(t_end=1.5e-3, snapshots=[5e-4, 1e-3, 1.5e-3], integrator="gear5")
    flushed = gc.simulate(chain, flush_subnormals=True, **kw).data
    ieee = gc.simulate(chain, flush_subnormals=False, **kw).data
    nudged = gc.simulate(gc.Chain(n=600, delta0=chain.delta0 * (1 + 2.0**-52)),
                         flush_subnormals=False, **kw).data
    tiny = np.finfo(np.float64).tiny
    for var in ("u", "v"):
        x = flushed[var].values
        assert not np.any((x != 0) & (np.abs(x) < tiny))  # no subnormal survives
    by_flush = np.abs(flushed.u.values - ieee.u.values).max()
    by_one_ulp = np.abs(nudged.u.values - ieee.u.values).max()
    assert 0 < by_one_ulp < 1e-9 * chain.delta0
    assert by_flush <= 10 * by_one_ulp


@pytest.mark.parametrize("integrator,r", [("gear5", 0.0), ("gear5", 1.0), ("verlet", 0.0),
                                          ("rk4", 0.0)])
def test_window_tolerance_is_a_rounding_level_perturbation(integrator, r):
    # The default window leaves out beads displaced by less than 1e-20 delta0. Judged as
    # the flushing above, against runs whose delta0 differs by one ulp either way (for
    # gear5: 1e-15 and 2e-14 m for r = 0; for r = 1, which is not chaotic, a few 1e-18 m;
    # rk4 amplifies more: 1.6e-13 and 2.0e-12 m, against 1.2e-17 m for the cut).
    chain = gc.Chain(n=600, traction_ratio=r)
    kw = dict(t_end=1.5e-3, snapshots=[5e-4, 1e-3, 1.5e-3], integrator=integrator)
    every_bead = gc.simulate(chain, window=False, **kw).data
    cut = gc.simulate(chain, **kw)
    assert cut.run.window_tolerance == 1e-20
    assert cut.diagnostics["window_threshold_m"] == 1e-20 * chain.delta0
    by_one_ulp = max(
        np.abs(gc.simulate(gc.Chain(n=600, traction_ratio=r,
                                    delta0=chain.delta0 * (1 + s * 2.0**-52)),
                           window=False, **kw).data.u.values - every_bead.u.values).max()
        for s in (1, -1))
    by_cut = np.abs(cut.data.u.values - every_bead.u.values).max()
    assert 0 < by_one_ulp < 1e-8 * chain.delta0
    assert by_cut <= 10 * by_one_ulp
    # the front, ahead of the chaos, moves by rounding only
    np.testing.assert_array_equal(cut.data.front_index.values, every_bead.front_index.values)
    np.testing.assert_allclose(cut.data.front_amplitude.values,
                               every_bead.front_amplitude.values, rtol=1e-13)


def test_a_coarse_window_tolerance_is_seen_above_rounding():
    # the test above can fail: a cut at 1e-12 delta0 (not allowed by Run) moves the chain
    # behind the front by ~1e-12 m, 100 times a one-ulp change of delta0
    from granchain.config import Run
    from granchain.integrate import run_simulation

    chain = gc.Chain(n=600)
    kw = dict(t_end=1.5e-3, snapshots=[1.5e-3], integrator="gear5")
    every_bead = gc.simulate(chain, window=False, **kw).data
    coarse = run_simulation(chain, Run(**kw).model_copy(update={"window_tolerance": 1e-12}))
    nudged = gc.simulate(gc.Chain(n=600, delta0=chain.delta0 * (1 - 2.0**-52)), window=False,
                         **kw).data
    by_one_ulp = np.abs(nudged.u.values - every_bead.u.values).max()
    assert np.abs(coarse.data.u.values - every_bead.u.values).max() > 10 * by_one_ulp
