"""Compiled kernels against their plain-numpy twins (granchain.reference)."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from granchain import reference
from granchain._kernels import forces, steppers
from granchain._kernels.laws import BilinearLaw
from granchain._kernels.observe import FIELDS, N_FIELDS, _energies, observe_scratch
from granchain.contact import BilinearContact
from granchain.integrate import INTEGRATORS, _gear5_amplification

N = 64
DT = 1e-8
MASS = 9.948e-4


def random_state(rng, rows):
    y = np.empty((rows, N))
    y[0] = rng.normal(scale=1e-4, size=N)
    for r in range(1, rows):
        y[r] = rng.normal(scale=1e-4 * 0.3**r, size=N)
    return y


def assert_close(actual, expected):
    scale = np.abs(expected).max(axis=-1, keepdims=True)
    assert np.all(np.abs(actual - expected) <= 1e-13 * scale)


@pytest.mark.parametrize("r", [0.0, 0.3, 1.0])
@pytest.mark.parametrize("lo,hi", [(1, N), (0, N), (1, 40), (5, 6)])
def test_accelerations_match_numpy(rng, r, lo, hi):
    law = BilinearContact(1e7, r)
    u = random_state(rng, 1)[0]
    inv_mass = 1.0 / rng.uniform(0.5 * MASS, 2 * MASS, size=N)
    acc = np.zeros(N)
    forces.accelerations(law.kernel_law(), u, inv_mass, acc, lo, hi)
    assert_close(acc, reference.accelerations(law, u, inv_mass, lo, hi))


TWINS = {"verlet": reference.verlet_step, "rk4": reference.rk4_step,
         "gear5": reference.gear5_step}


def one_step(integrator, law, y, work, inv_mass, lo, hi):
    """One step of the compiled loop's step (kept state, no flush-to-zero)."""
    steppers.step_now(integrator, law, y, work, inv_mass, lo, hi, True, False)


STEPS = {"verlet": one_step, "rk4": one_step, "gear5": one_step}


@pytest.mark.parametrize("name", ["verlet", "rk4", "gear5"])
@pytest.mark.parametrize("r", [0.0, 0.5, 1.0])
@pytest.mark.parametrize("lo,hi", [(1, N), (0, N), (1, 30)])
def test_one_step_matches_numpy_twin(rng, name, r, lo, hi):
    law = BilinearContact(1e7, r)
    kernel = INTEGRATORS[name].kernel
    y = random_state(rng, steppers.STATE_ROWS[kernel])
    inv_mass = np.full(N, 1.0 / MASS)
    work = np.zeros((steppers.WORK_ROWS[kernel], N))
    steppers.prepare_now(kernel(DT), y.copy(), work, lo, N, True)  # rk4: a held bead's stages
    expected = TWINS[name](DT, law, y, inv_mass, lo, hi)
    if name == "gear5":
        # the twin steps the predicted Nordsieck vector, the kernel its differences
        y = steppers.GEAR5_DIFFERENCES @ y
    STEPS[name](kernel(DT), law.kernel_law(), y, work, inv_mass, lo, hi)
    if name == "gear5":
        expected, corrected = expected
        # the current state the step keeps: corrected u and r_1 on the advanced beads
        assert_close(work[1:3, lo:hi], corrected[0:2, lo:hi])
        y = steppers.GEAR5_FROM_DIFFERENCES @ y
    assert_close(y, expected)


@pytest.mark.parametrize("r", [0.0, 0.5])
@pytest.mark.parametrize("lo,hi", [(1, N), (0, N), (1, 30)])
def test_verlet_velocity_matches_numpy_twin(rng, r, lo, hi):
    law = BilinearContact(1e7, r)
    y = random_state(rng, 2)
    work = np.full((1, N), np.nan)
    inv_mass = np.full(N, 1.0 / MASS)
    v = steppers.verlet_velocity(steppers.Verlet(DT), law.kernel_law(), y, work, inv_mass,
                                 lo, hi)
    expected = reference.verlet_velocity(DT, law, y, inv_mass, lo, hi)
    assert_close(v[:hi], expected[:hi])


@pytest.mark.parametrize("r", [0.0, 1.0])
def test_kick_drift_verlet_is_textbook_velocity_verlet(rng, r):
    # the textbook form on (u, v, a), written out here, against the kernel's (u, w) form
    law = BilinearContact(1e7, r)
    inv_mass = np.full(N, 1.0 / MASS)
    u, v = random_state(rng, 2)
    u[0], v[0] = 0.0, 0.0  # held bead
    a = reference.accelerations(law, u, inv_mass)
    y = np.array([u.copy(), v - 0.5 * DT * a])
    work = np.zeros((1, N))
    for _ in range(200):
        v = v + 0.5 * DT * a
        u = u + DT * v
        u[0], v[0] = 0.0, 0.0
        a = reference.accelerations(law, u, inv_mass)
        v = v + 0.5 * DT * a
        one_step(steppers.Verlet(DT), law.kernel_law(), y, work, inv_mass, 1, N)
    vel = steppers.verlet_velocity(steppers.Verlet(DT), law.kernel_law(), y, work, inv_mass,
                                   1, N)
    assert_close(y[0], u)
    np.testing.assert_allclose(vel, v, rtol=0, atol=1e-12 * np.abs(v).max())


def test_gear5_kernel_is_the_amplification_matrix_used_for_its_stability_limit():
    # bead 1 tied to the held bead 0 by one spring: x'' = -(k/m) x
    k = 1e7
    omega = np.sqrt(k / MASS)
    dt = 0.3 / omega
    r = np.zeros((6, 2))
    r[:, 1] = [1e-4, 2e-5, -3e-5, 1e-6, 4e-7, -2e-8]
    amplification = _gear5_amplification(omega * dt)
    work = np.zeros((3, 2))
    y = r.copy()
    to_differences = steppers.GEAR5_DIFFERENCES @ steppers.GEAR5_PREDICTOR
    steppers.prepare_now(steppers.Gear5(dt), y, work, 1, 2, True)
    np.testing.assert_array_equal(work[1:3], r[0:2])  # the state at t = 0 is kept
    np.testing.assert_allclose(y[:, 1], to_differences @ r[:, 1], rtol=1e-15)
    law = BilinearContact(k, 1.0).kernel_law()
    inv_mass = np.array([0.0, 1 / MASS])
    for _ in range(3):  # corrected r' = A r; stored: the prediction P r' in differences
        r[:, 1] = amplification @ r[:, 1]
        one_step(steppers.Gear5(dt), law, y, work, inv_mass, 1, 2)
        np.testing.assert_allclose(work[1:3, 1], r[0:2, 1], rtol=1e-13, atol=1e-22)
        np.testing.assert_allclose(y[:, 1], to_differences @ r[:, 1], rtol=1e-13,
                                   atol=1e-22)
    assert 0.3 < INTEGRATORS["gear5"].stability < 0.6  # far below verlet's 2


def test_gear5_difference_form_constants_are_exact():
    from fractions import Fraction
    from math import comb

    exact = [Fraction(3, 16), Fraction(251, 360), 1, Fraction(11, 18), Fraction(1, 6),
             Fraction(1, 60)]
    assert steppers.GEAR5_CORRECTOR == tuple(float(c) for c in exact)
    # T from its definition: the backward differences of q(s) = sum_k r_k s^k at s = 0
    t = [[sum((-1) ** i * comb(j, i) * (-i) ** k for i in range(j + 1)) for k in range(6)]
         for j in range(6)]
    np.testing.assert_array_equal(steppers.GEAR5_DIFFERENCES, np.array(t, dtype=float))
    np.testing.assert_allclose(steppers.GEAR5_FROM_DIFFERENCES @ steppers.GEAR5_DIFFERENCES,
                               np.eye(6), atol=1e-14)
    # in differences the predictor is the running sum Q (exact: small integers)
    q = steppers.GEAR5_DIFFERENCES @ steppers.GEAR5_PREDICTOR @ np.linalg.inv(
        steppers.GEAR5_DIFFERENCES)
    np.testing.assert_allclose(q, np.triu(np.ones((6, 6))), atol=1e-12)
    # G = Q T C, rounded once from exact fractions
    tc = [sum(t[j][m] * exact[m] for m in range(6)) for j in range(6)]
    g = [sum(tc[k] for k in range(j, 6)) for j in range(6)]
    assert steppers.GEAR5_DIFFERENCE_CORRECTOR == tuple(float(x) for x in g)
    assert g == [Fraction(643, 240), Fraction(299, 120), Fraction(7, 3), Fraction(13, 6), 2, 2]
    inverse = np.linalg.inv(np.array(t, dtype=float))
    np.testing.assert_allclose(steppers.GEAR5_R1_WEIGHTS, inverse[1], atol=1e-15)
    np.testing.assert_allclose(steppers.GEAR5_R2_WEIGHTS, inverse[2], atol=1e-15)


@pytest.mark.parametrize("lo", [0, 1])
def test_observation_matches_numpy_twin(rng, lo):
    law = BilinearContact(1e7, 0.2)
    u = random_state(rng, 1)[0]
    v = np.abs(rng.normal(size=N)) * np.exp(-0.2 * (np.arange(N) - 30.0) ** 2)
    v[:25] = -0.1
    mass = np.full(N, MASS)
    e0 = 3.0
    params = np.array([e0, 1e-2, 1e-6, 1e9, e0])  # E(0), thresholds, limit, scale
    row = np.zeros(N_FIELDS)
    steppers.observe_now(steppers.RK4(DT), law.kernel_law(), np.array([u, v]),
                         np.zeros((5, N)), 1.0 / mass, mass, lo, N, 1.0, params, row, True)
    expected = reference.observe(law, u, v, mass, lo, 1e-2, 1e-6, e0)
    for col, name in enumerate(FIELDS[1:], start=1):
        assert row[col] == pytest.approx(expected[name], rel=1e-13), name


@settings(max_examples=60, deadline=None)
@given(n=st.integers(2, 1100), hi_fraction=st.floats(0.0, 1.0), lo=st.sampled_from([0, 1]),
       ties=st.integers(0, 3), seed=st.integers(0, 2**32 - 1), sign=st.sampled_from([1, -1]))
def test_observation_matches_numpy_twin_across_blocks(n, hi_fraction, lo, ties, seed, sign):
    # the kernel finds the fastest and the leading bead through maxima of blocks of beads:
    # maxima tied across blocks, edges of blocks and of the range, no front at all
    from granchain._kernels.observe import _BLOCK

    assert 4 * _BLOCK <= 1100  # several blocks are drawn
    rng = np.random.default_rng(seed)
    law = BilinearContact(1e7, 0.2)
    hi = min(n, lo + 1 + int(hi_fraction * (n - lo)))
    v = sign * np.abs(rng.normal(size=n)) * np.exp(-rng.uniform(0, 40, size=n))
    v[rng.integers(0, n, size=n // 3)] *= -1.0
    if ties and hi > lo:
        v[rng.integers(lo, hi, size=ties)] = v[lo:hi].max()
    u = np.cumsum(rng.normal(scale=1e-6, size=n))
    u[hi:], v[hi:] = 0.0, 0.0  # the kernel is told that beads >= hi are at rest
    mass = np.full(n, MASS)
    params = np.array([3.0, 1e-2, 1e-6, 1e9, 3.0])
    row = np.zeros(N_FIELDS)
    steppers.observe_now(steppers.RK4(DT), law.kernel_law(), np.array([u, v]),
                         np.zeros((5, n)), 1.0 / mass, mass, lo, hi - 1, 1.0, params, row, True)
    expected = reference.observe(law, u, v, mass, lo, 1e-2, 1e-6, 3.0)
    for col, name in enumerate(FIELDS[1:], start=1):
        if name in ("front_index", "front_width", "leading_index"):
            assert row[col] == expected[name], name
        else:
            assert row[col] == pytest.approx(expected[name], rel=1e-13, nan_ok=True), name


@pytest.mark.parametrize("lo", [0, 1])
@pytest.mark.parametrize("front", [250, 255, 256, 257, 258])
@pytest.mark.parametrize("lead", [1, 2, 4, 255, 256, 257, 300])
@pytest.mark.parametrize("tie", [False, True])
def test_fastest_and_leading_bead_at_the_edges_of_blocks(lo, front, lead, tie):
    # the blocks of observe._BLOCK = 256 beads start at lo + 256 b; one fast bead (the
    # front, width 1) and a slower one (or, with tie, one as fast) beyond it, on either
    # side of an edge of a block
    n = 600
    v = np.zeros(n)
    v[front] = 1.0
    v[front + lead] = 1.0 if tie else 2e-6  # 2e-6: above the leading threshold, 1e-6 A
    row = np.zeros(N_FIELDS)
    law = BilinearContact(1e7, 0.0)
    mass = np.full(n, MASS)
    steppers.observe_now(steppers.RK4(DT), law.kernel_law(), np.array([np.zeros(n), v]),
                         np.zeros((5, n)), 1.0 / mass, mass, lo, n - 1, 1.0,
                         np.array([1.0, 1e-2, 1e-6, 1e9]), row, True)
    expected = reference.observe(law, np.zeros(n), v, mass, lo, 1e-2, 1e-6, 1.0)
    assert row[FIELDS.index("front_index")] == expected["front_index"] == front
    assert row[FIELDS.index("leading_index")] == expected["leading_index"] == front + lead


@settings(max_examples=200, deadline=None)
@given(delta=st.floats(-1e-2, 1e-2), r=st.floats(0, 1), k=st.floats(1e3, 1e10))
def test_contact_law_is_repulsive_monotone_and_its_energy_is_the_integral(delta, r, k):
    law = BilinearContact(k, r)
    f = float(law.force(delta))
    assert (f >= 0) == (delta >= 0) or f == 0.0
    if r == 0 and delta < 0:
        assert f == 0.0  # no tension
    assert float(law.force(delta + 1e-6)) >= f  # monotone
    h = 1e-9
    numeric = (float(law.energy(delta + h)) - float(law.energy(delta - h))) / (2 * h)
    assert numeric == pytest.approx(f, rel=1e-5, abs=k * 1e-9)


@pytest.mark.parametrize("name", ["verlet", "rk4", "gear5"])
@pytest.mark.parametrize("n,t_end", [(400, 2e-3), (60, 1.5e-3)])  # front inside / at the end
def test_exact_window_on_and_off_are_bit_identical(name, n, t_end):
    import granchain as gc

    chain = gc.Chain(n=n)
    kw = dict(t_end=t_end, integrator=name, snapshots=[t_end / 2, t_end],
              record_contacts=True, contacts_every=1e-5, contacts_first=50)
    on = gc.simulate(chain, window=True, window_tolerance=0.0, **kw).data
    off = gc.simulate(chain, window=False, **kw).data
    for var in on.data_vars:
        np.testing.assert_array_equal(on[var].values, off[var].values, err_msg=var)
    if n == 400:  # the window really skipped beads, and the tolerance skips more
        assert on.attrs["diag_bead_steps"] < off.attrs["diag_bead_steps"]
        cut = gc.simulate(chain, **kw).data
        assert cut.attrs["diag_bead_steps"] < 0.7 * on.attrs["diag_bead_steps"]


def test_extend_active_with_a_threshold_looks_at_the_displacements_in_the_margin():
    y = np.zeros((2, 10))
    y[0, :4] = 1.0
    y[1, 4] = 5.0  # a velocity: not a displacement
    assert steppers.extend_active(y, 2) == 5  # exact: any nonzero entry
    assert steppers.extend_active(y, 2, 0.5, 2) == 4
    y[0, 4:6] = [1e-3, 0.7]  # bead 4 below the threshold, bead 5 above it
    assert steppers.extend_active(y, 4, 0.5, 2) == 6
    assert steppers.extend_active(y, 4, 0.5, 1) == 4  # bead 5 is beyond the margin
    y[0, 6:] = 1.0  # the search goes on from each new edge
    assert steppers.extend_active(y, 4, 0.5, 2) == 10
    y[0, 7] = np.nan  # a NaN does not extend the window (the observation reports it)
    assert steppers.extend_active(y, 7, 0.5, 1) == 7


def two_equal_states(rng, name):
    """(kernel, inv_mass, (y, work), (y2, work2)): one random state twice, to step two ways."""
    kernel = INTEGRATORS[name].kernel
    y = random_state(rng, steppers.STATE_ROWS[kernel])
    work = np.zeros((steppers.WORK_ROWS[kernel], N))
    return kernel, np.full(N, 1.0 / MASS), (y, work), (y.copy(), work.copy())




def parallel_step(integrator, law, y, work, inv_mass, lo, hi, nblocks, flush):
    steppers.step_parallel_now(integrator, law, y, work, inv_mass, lo, hi, nblocks, flush,
                               True)


PARALLEL = {"verlet": parallel_step, "rk4": parallel_step, "gear5": parallel_step}


@pytest.mark.parametrize("name", ["verlet", "rk4", "gear5"])
@pytest.mark.parametrize("nblocks", [2, 3, 7])
def test_parallel_step_is_bit_identical_to_the_serial_step(rng, name, nblocks):
    # the law of the default chain (no tension): the blocks compiled here are those of
    # the runs on two threads below, which so need compile only their loop
    law = BilinearContact(1e7, 0.0).kernel_law()
    kernel, inv_mass, (y, work), (y2, work2) = two_equal_states(rng, name)
    for _ in range(3):
        STEPS[name](kernel(DT), law, y, work, inv_mass, 1, 50)
        PARALLEL[name](kernel(DT), law, y2, work2, inv_mass, 1, 50, nblocks, True)
    np.testing.assert_array_equal(y, y2)
    np.testing.assert_array_equal(work, work2)  # gear5: the kept current state too


@pytest.mark.parametrize("name", ["verlet", "gear5", "rk4"])
def test_a_run_on_two_threads_is_bit_identical(name):
    import granchain as gc

    kw = dict(t_end=1e-3, integrator=name, snapshots=[5e-4, 1e-3])
    one = gc.simulate(gc.Chain(n=300), **kw).data
    two = gc.simulate(gc.Chain(n=300), threads=2, parallel_min_beads=20, **kw).data
    for var in one.data_vars:
        np.testing.assert_array_equal(one[var].values, two[var].values, err_msg=var)


@pytest.mark.parametrize("name", ["verlet", "rk4", "gear5"])
def test_no_tension_law_is_bilinear_law_at_r0_to_the_bit(rng, name):
    from granchain._kernels.laws import BilinearLaw, NoTensionLaw

    assert isinstance(BilinearContact(1e7, 0.0).kernel_law(), NoTensionLaw)
    kernel, inv_mass, (y, work), (y2, work2) = two_equal_states(rng, name)
    for _ in range(5):
        STEPS[name](kernel(DT), NoTensionLaw(1e7), y, work, inv_mass, 1, N)
        STEPS[name](kernel(DT), BilinearLaw(1e7, 0.0), y2, work2, inv_mass, 1, N)
    np.testing.assert_array_equal(y, y2)
    rows = []
    for law in (NoTensionLaw(1e7), BilinearLaw(1e7, 0.0)):
        row = np.zeros(N_FIELDS)
        steppers.observe_now(kernel(DT), law, y, work, inv_mass, MASS * np.ones(N), 1, N - 1,
                             1.0 / DT, np.array([3.0, 1e-2, 1e-6, 1e9, 3.0]), row, True)
        rows.append(row)
    np.testing.assert_array_equal(rows[0], rows[1])


@pytest.mark.parametrize("name", ["verlet", "gear5"])
def test_resumed_on_two_threads_is_bit_identical_to_one_thread(tmp_path, name):
    import granchain as gc
    from granchain.integrate import Simulation

    chain = gc.Chain(n=400)
    run = gc.Run(t_end=2e-3, integrator=name, snapshots=[1e-3, 2e-3], parallel_min_beads=20)
    whole = Simulation(chain, run)
    ckpt = tmp_path / "c.npz"
    whole.advance(checkpoint=ckpt, checkpoint_every=0.0)  # last checkpoint: mid-run
    resumed = Simulation.from_checkpoint(ckpt, threads=2)
    assert 0 < resumed.step_no < run.n_steps
    resumed.advance()
    one, two = whole.result().data, resumed.result().data
    for var in one.data_vars:
        np.testing.assert_array_equal(one[var].values, two[var].values, err_msg=var)


@pytest.mark.parametrize("name", ["verlet", "rk4", "gear5"])
@pytest.mark.parametrize("r", [0.0, 0.5])
@pytest.mark.parametrize("moving", [12, 297, 300])  # a shock; up to / at the free end
def test_initial_state_over_the_moving_beads_is_the_whole_chain_computation(rng, name, r,
                                                                            moving):
    import granchain as gc

    chain = gc.Chain(n=300, traction_ratio=r)
    u0, v0 = np.zeros(300), np.zeros(300)
    u0[:moving] = rng.normal(scale=1e-4, size=moving)
    v0[:moving - 2] = rng.normal(scale=1e-2, size=moving - 2)
    inv_mass = np.full(300, 1.0 / chain.mass)
    spec = INTEGRATORS[name]
    y = spec.initial_state(chain.law, u0, v0, inv_mass, 1, DT)
    a0 = np.zeros(300)
    forces.accelerations(chain.law.kernel_law(), u0, inv_mass, a0, 1, 300)
    whole = spec.initial_rows(chain.law, u0, v0, a0, inv_mass, 1, DT)
    np.testing.assert_array_equal(y, whole)
    last = np.flatnonzero(np.any(whole != 0.0, axis=0))[-1]
    assert steppers.last_nonzero(y, 300) == last
    assert last < spec.initial_reach(chain.model(), moving, 300, 1)  # zero from there on
    assert steppers.last_nonzero(y, last) == np.flatnonzero(np.any(whole[:, :last] != 0.0,
                                                                   axis=0))[-1]
    assert steppers.last_nonzero(np.zeros((2, 5)), 5) == -1


@settings(deadline=None)  # the first call compiles
@given(st.integers(0, 50), st.integers(0, 50))
def test_aligned_parts_split_a_range_at_an_even_bead(i0, i1):
    (a0, a1), (b0, b1) = forces.aligned_parts(i0, i1)
    assert a0 == i0 and a1 == b0 and b1 == i1  # the same beads, in order
    if i1 > i0:
        assert a1 - a0 <= 1 and (b0 % 2 == 0 or b0 == i1)


_finite = st.floats(-1e100, 1e100, allow_nan=False, allow_infinity=False)


@settings(deadline=None)  # the first call compiles
@given(_finite, _finite, _finite)
def test_fma_rounds_once(a, b, c):
    from fractions import Fraction

    exact = Fraction(a) * Fraction(b) + Fraction(c)
    assert _fma(a, b, c) == float(exact)  # the exact value, rounded once


def _fma(a, b, c):
    from numba import njit

    from granchain._kernels.arith import fma

    global _fma
    _fma = njit(lambda x, y, z: fma(x, y, z))
    return _fma(a, b, c)


@pytest.mark.parametrize("name", ["verlet", "rk4", "gear5"])
def test_what_is_observed_does_not_change_the_trajectory(name):
    # gear5 writes its corrected state only on observed steps: the stored prediction, and
    # so every later state, must not depend on which steps those were
    import granchain as gc

    chain = gc.Chain(n=200)
    kw = dict(t_end=6e-4, integrator=name, snapshots=[6e-4])
    dense = gc.simulate(chain, sample_every=1e-8, **kw).data
    sparse = gc.simulate(chain, sample_every=2e-4, **kw).data
    np.testing.assert_array_equal(dense.u.values, sparse.u.values)
    np.testing.assert_array_equal(dense.v.values, sparse.v.values)
    np.testing.assert_array_equal(dense.energy.values[::20000], sparse.energy.values)


def test_kernels_are_cached_under_a_digest_of_all_their_sources(tmp_path):
    # numba checks only the defining file's timestamp; a change in a file a kernel
    # inlines (observe.py into steppers.run_segment) must still compile afresh
    import os
    import shutil
    from pathlib import Path

    import granchain._kernels as kernels

    source = Path(kernels.__file__).parent
    copy = tmp_path / "_kernels"
    copy.mkdir()
    for path in source.glob("*.py"):
        shutil.copy(path, copy / path.name)
    def digest(folder=None):
        return os.path.basename(kernels.kernel_cache_dir(folder))

    assert digest(copy) == digest()
    with open(copy / "observe.py", "a") as fh:
        fh.write("# an edit\n")
    assert digest(copy) != digest()
    cache_path = steppers.run_segment._cache._cache_path
    assert cache_path.startswith(kernels.kernel_cache_dir())


def test_stale_kernel_caches_are_pruned(tmp_path):
    import os
    import time

    import granchain._kernels as kernels

    current = tmp_path / "granchain-kernels-0000000000000000"
    stale = tmp_path / "granchain-kernels-1111111111111111"
    recent = tmp_path / "granchain-kernels-2222222222222222"
    other = tmp_path / "another-package"
    for folder in (current, stale, recent, other):
        folder.mkdir()
        (folder / "x.nbi").write_bytes(b"")
    old = time.time() - 2 * kernels.STALE_CACHE_AGE_S
    for folder in (current, stale, other):
        os.utime(folder, (old, old))
    assert kernels.prune_stale_caches(str(current)) == [str(stale)]
    assert current.exists() and recent.exists() and other.exists() and not stale.exists()


def test_gear5_rounding_against_the_textbook_method_in_extended_precision():
    # The difference form is the textbook (Nordsieck) method in another basis; what it
    # changes is rounding. Against the textbook method in 80-bit long double on the
    # harmonic chain (linear: no chaos), the kernel's positions after 1e4 steps are off by
    # 8.7e-18 m (~80 ulps of u, a random walk of rounding); numpy's float64 matrix
    # products of the textbook form (reference.gear5_step) are off by 2.9e-17 m.
    import math

    import granchain as gc

    ld = np.longdouble
    n, dt = 40, 1e-8
    chain = gc.Chain(n=n, traction_ratio=1.0)
    law = BilinearContact(chain.stiffness, 1.0)
    inv_mass = np.full(n, 1 / chain.mass)
    u0 = np.zeros(n)
    u0[0] = chain.delta0
    r = INTEGRATORS["gear5"].initial_state(chain.law, u0, np.zeros(n), inv_mass, 1, dt)
    pascal = np.array([[ld(math.comb(j, i)) for j in range(6)] for i in range(6)])
    corrector = np.array([ld(3) / 16, ld(251) / 360, ld(1), ld(11) / 18, ld(1) / 6,
                          ld(1) / 60])
    k, m, h2 = ld(chain.stiffness), ld(chain.mass), ld(0.5) * ld(dt) * ld(dt)
    predicted = pascal @ r.astype(ld)
    y, work = r.copy(), np.zeros((3, n))
    steppers.prepare_now(steppers.Gear5(dt), y, work, 1, n, True)
    for _ in range(10_000):
        f = k * (predicted[0, :-1] - predicted[0, 1:])
        a = np.zeros(n, dtype=ld)
        a[1:-1] = (f[:-1] - f[1:]) / m
        a[-1] = f[-1] / m
        corrected = predicted + corrector[:, None] * (h2 * a - predicted[2])[None, :]
        corrected[:, 0] = predicted[:, 0]  # the held bead
        predicted = pascal @ corrected
        one_step(steppers.Gear5(dt), law.kernel_law(), y, work, inv_mass, 1, n)
    error = float(np.abs(work[1].astype(ld) - corrected[0]).max())
    assert 0 < error < 2e-17  # ~2x the measured 8.7e-18


def test_a_serial_run_does_not_compile_the_parallel_steps(tmp_path):
    # the parallel steps take about as long to compile as the serial loop; a run on one
    # thread (the default) must not pay for them (fresh process, empty kernel cache)
    import os
    import subprocess
    import sys

    code = ("import granchain as gc; from granchain._kernels import stepping as s; "
            "gc.simulate(gc.Chain(n=40), t_end=1e-5, dt=1e-8, integrator='verlet'); "
            "print(len(s._pass_in_blocks.signatures))")
    env = {**os.environ, "XDG_CACHE_HOME": str(tmp_path)}
    env.pop("NUMBA_CACHE_DIR", None)
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                         text=True, check=True).stdout.split()
    assert out == ["0"]  # no pass compiled in blocks (two threads: one per pass type)


def _in_lanes(terms):
    """The sum of terms in the kernel's fixed order: term i into partial sum i % 8 (the
    last len % 8 into the first), in order, then ((s0 + s1) + (s2 + s3)) + ((s4 + s5) +
    (s6 + s7)); plain Python floats, so every addition is one IEEE addition."""
    lanes = [0.0] * 8
    whole = len(terms) - len(terms) % 8
    for i, x in enumerate(terms):
        lanes[i % 8 if i < whole else 0] += float(x)
    return (((lanes[0] + lanes[1]) + (lanes[2] + lanes[3]))
            + ((lanes[4] + lanes[5]) + (lanes[6] + lanes[7])))


@pytest.mark.parametrize("n, hi", [(5, 5), (300, 300), (1500, 1500), (1500, 773), (600, 257)])
def test_energies_are_summed_in_one_fixed_order_to_the_bit(rng, n, hi):
    # the order is the code's, not the compiler's: a reassociated sum rounded differently
    # in a kernel compiled in its process and the same kernel loaded from numba's cache
    u = np.zeros(n)
    v = np.zeros(n)
    u[:hi] = np.cumsum(rng.uniform(-1e-6, 1e-6, hi))
    v[:hi] = rng.normal(size=hi)
    mass = rng.uniform(0.5, 2.0, n)
    k, r, v_scale = 1e7, 0.3, 1.25
    kinetic, potential = _energies(BilinearLaw(k, r), u, v, v_scale, mass, hi,
                                   observe_scratch(n))
    w = v[:hi] * v_scale
    assert kinetic == 0.5 * _in_lanes(mass[:hi] * w * w)
    delta = u[:min(hi, n - 1)] - u[1:min(hi, n - 1) + 1]
    push, pull = np.maximum(delta, 0.0), np.minimum(delta, 0.0)
    assert potential == _in_lanes(0.5 * k * (push * push + r * pull * pull))
