"""The contact, excitation and boundary tables: the contract's spellings, what they build,
their one-line errors, results that carry the new observations, reruns and resumes."""

import contextlib
import math
import os

import numpy as np
import pytest
from typer.testing import CliRunner

import granchain as gc
from granchain.cli import app
from granchain.config import load_config
from granchain.integrate import Simulation

runner = CliRunner()

CONTRACT = """
[chain]
n = 120
radius = 4.76e-3
density = 7850
[contact]
law = "hertz"
young = 2e11
poisson = 0.3
[excitation]
kind = "striker"
velocity = 0.5
mass = 0.01
[boundary]
right = "wall"
precompression = 0.0
[run]
t_end = 4e-4
dt = 5e-8
integrator = "rk4"
sensors = [10, 50, 100]
record_maxima = true
sample_every = 1e-6
snapshots = [4e-4]
"""


def test_the_contracts_spellings_build_the_model(tmp_path):
    path = tmp_path / "c.toml"
    path.write_text(CONTRACT)
    cfg = load_config(path)
    model = cfg.chain.model()
    assert model.law.name == "hertz" and model.law.exponent == 1.5
    assert model.left.kind == "free"  # a striker's default
    assert model.right.kind == "wall"
    assert model.masses[0] == 0.01 and model.masses[1] == pytest.approx(cfg.chain.mass)
    assert cfg.run.sensors == [10, 50, 100]
    # the same tables as keyword arguments, and the TOML layout back
    chain = gc.Chain(n=120, radius=4.76e-3, density=7850,
                     contact={"law": "hertz", "young": 2e11, "poisson": 0.3},
                     excitation={"kind": "striker", "velocity": 0.5, "mass": 0.01},
                     boundary={"right": "wall"})
    assert chain == cfg.chain
    assert set(cfg.sections()) == {"chain", "contact", "excitation", "boundary", "run"}


def test_a_run_stores_the_new_observations_with_units_and_reruns_to_the_bit(tmp_path):
    path = tmp_path / "c.toml"
    path.write_text(CONTRACT)
    result = runner.invoke(app, ["run", str(path), "--out", str(tmp_path / "r.nc"), "-q"])
    assert result.exit_code == 0, result.output
    res = gc.load(tmp_path / "r.nc")
    d = res.data
    assert d.contact_force.dims == ("t", "sensor")
    assert list(d.sensor.values) == [10, 50, 100]
    assert d.contact_force.attrs["units"] == "N" and d.wall_force.attrs["units"] == "N"
    assert d.v_max.attrs["units"] == "m s-1" and d.force_max.attrs["units"] == "N"
    assert d.mass.values[0] == 0.01
    # the sensor reads the contact's own force, and the maxima bound every sample
    assert float(d.contact_force.sel(sensor=10).max()) <= float(d.force_max[10])
    assert float(d.force_max[10]) > 0.0
    assert d.attrs["contact_law"] == "hertz" and d.attrs["excitation_kind"] == "striker"
    again = gc.rerun(res)
    for name in ("u", "v", "contact_force", "wall_force", "v_max", "force_max", "energy"):
        np.testing.assert_array_equal(again.data[name].values, d[name].values, err_msg=name)


def _resumed_and_uninterrupted(interrupt_and_resume, chain, run, fraction):
    """(resumed, uninterrupted) result data of a run stopped after ``fraction`` of its
    steps, checkpointed and resumed."""
    reference = Simulation(chain, run)
    reference.advance()
    resumed = interrupt_and_resume(chain, run, fraction)
    resumed.advance()
    a, b = resumed.result().data, reference.result().data
    for name in a.data_vars:
        np.testing.assert_array_equal(a[name].values, b[name].values, err_msg=name)
    return a, b


def test_a_loaded_hertz_run_resumes_to_the_bit(interrupt_and_resume):
    chain = gc.Chain(n=200, radius=5e-3, density=7850.0,
                     contact={"law": "hertz", "young": 2e11, "poisson": 0.3},
                     excitation={"kind": "velocity", "beads": [3], "velocity": 0.1},
                     boundary={"left": "wall", "right": "wall", "precompression": 5.0})
    run = gc.Run(t_end=4e-4, dt=2e-8, integrator="gear5", sensors=[5, 150],
                 record_maxima=True, sample_every=1e-6, snapshots=[2e-4, 4e-4])
    _, b = _resumed_and_uninterrupted(interrupt_and_resume, chain, run, 0.4)
    assert float(b.energy_error.max()) < 1e-6


def test_a_force_pulse_run_resumes_to_the_bit(interrupt_and_resume):
    chain = gc.Chain(n=150, radius=5e-3, density=7850.0,
                     contact={"law": "hertz", "young": 2e11, "poisson": 0.3},
                     excitation={"kind": "force", "peak": 50.0, "duration": 3e-5})
    run = gc.Run(t_end=3e-4, dt=5e-9, integrator="gear5", sample_every=1e-6,
                 snapshots=[3e-4])
    _, b = _resumed_and_uninterrupted(interrupt_and_resume, chain, run, 0.05)  # inside the pulse
    assert b.work.attrs["units"] == "J" and float(b.work[-1]) > 0


def test_the_hertz_stability_limit_comes_from_the_largest_overlap_energy_allows():
    # a striker of mass M at v0: at most M v0^2 / 2 = (2/5) A d^(5/2) in one contact
    chain = gc.Chain(n=50, radius=5e-3, density=7850.0,
                     contact={"law": "hertz", "young": 2e11, "poisson": 0.3},
                     excitation={"kind": "striker", "velocity": 2.0})
    a = chain.law.prefactor
    d_max = (0.5 * chain.mass * 4.0 / (0.4 * a)) ** 0.4
    stiffness = 1.5 * a * math.sqrt(d_max)
    omega = 2 * math.sqrt(stiffness / chain.mass)
    assert chain.model().omega_max == pytest.approx(omega, rel=1e-9)
    limit = min(2.0, gc.INTEGRATORS["rk4"].stability) / omega  # as check_compatible
    for factor, ok in ((0.99, True), (1.01, False)):
        dt = factor * limit
        run = {"t_end": 10 * dt, "dt": dt, "sample_every": dt, "integrator": "rk4",
               "record_maxima": True}
        if ok:
            gc.simulate(chain, **run)
        else:
            with pytest.raises(gc.ConfigError, match="stability limit of rk4"):
                gc.simulate(chain, **run)


BAD = [
    (["contact.law='hooke'"], "contact.law"),
    (["contact.law='power'", "contact.prefactor=1e9", "contact.exponent=0.5"],
     "contact.exponent"),
    (["contact.law='power'", "contact.prefactor=1e9"], "contact.exponent"),
    (["contact.law='hertz'", "contact.poisson=0.3"], "contact.young"),
    (["contact.law='hertz'", "contact.young=2e11", "contact.poisson=0.6"], "contact.poisson"),
    (["contact.law='toda'", "contact.a=1"], "contact.b"),
    (["contact.law='toda'", "contact.a=1", "contact.b=1", "contact.young=1"],
     "contact.young"),
    (["excitation.kind='laser'"], "excitation.kind"),
    (["excitation.kind='striker'"], "excitation.velocity"),
    (["excitation.kind='striker'", "excitation.velocity=0"], "excitation.velocity"),
    (["excitation.kind='striker'", "excitation.velocity=-1"], "excitation.velocity"),
    (["excitation.kind='striker'", "excitation.velocity=nan"], "excitation.velocity"),
    (["excitation.kind='striker'", "excitation.velocity=1", "excitation.mass=0"],
     "excitation.mass"),
    (["excitation.kind='striker'", "excitation.velocity=1", "excitation.mass=inf"],
     "excitation.mass"),
    (["excitation.kind='striker'", "excitation.velocity=1", "boundary.left='held'"],
     "boundary.left"),
    (["excitation.kind='velocity'", "excitation.velocity=1", "excitation.beads=[5000]"],
     "excitation.beads"),
    (["boundary.precompression=-1"], "boundary.precompression"),
    (["excitation.kind='force'", "excitation.peak=10"], "excitation.duration"),
    (["excitation.kind='force'", "excitation.peak=10", "excitation.duration=0"],
     "excitation.duration"),
    (["excitation.kind='force'", "excitation.peak=-1", "excitation.duration=1e-5"],
     "excitation.peak"),
    (["excitation.kind='force'", "excitation.peak=10", "excitation.duration=1e-5",
      "boundary.left='held'"], "boundary.left"),
    (["boundary.right='held'"], "boundary.right"),
    (["run.sensors=[1499]"], "run.sensors"),
    (["run.sensors=[-1]"], "run.sensors"),
    (["contact.law='hertz'", "contact.young=2e11", "contact.poisson=0.3", "run.dt=1e-5",
      "run.sample_every=1e-5", "run.t_end=1e-3"], "stability limit"),
]


@pytest.mark.parametrize("overrides, parameter", BAD)
def test_bad_new_keys_give_one_line_naming_the_parameter_and_exit_2(tmp_path, overrides,
                                                                    parameter):
    args = ["run", "--out", "o.nc", "-q"]
    for item in overrides:
        args += ["--set", item]
    with contextlib.chdir(tmp_path):
        result = runner.invoke(app, args)
        assert result.exit_code == 2, result.output
        lines = [line for line in result.output.strip().splitlines() if line]
        assert len(lines) == 1, result.output
        assert parameter in lines[0], lines[0]
        assert not os.path.exists("o.nc")


@pytest.mark.parametrize("tables", [{}, {"boundary": {"right": "wall"}},
                                    {"excitation": {"kind": "striker", "velocity": 1.0,
                                                    "mass": 1e-4}}])
def test_the_bilinear_chains_quick_omega_max_is_the_models(tables):
    chain = gc.Chain(n=30, **tables)
    assert chain.omega_max == chain.model().omega_max
