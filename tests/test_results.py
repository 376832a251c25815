"""Result files: contents, units, attributes, round trip."""

import json
import os

import numpy as np
import pytest

import granchain as gc


@pytest.fixture(scope="module")
def result():
    return gc.simulate(gc.Chain(n=120), t_end=5e-4, snapshots=[2e-4, 5e-4],
                       record_contacts=True, contacts_every=5e-5, contacts_first=20)


def test_result_has_the_documented_variables_with_units(result):
    d = result.data
    for name in ("u", "v", "energy", "energy_error", "front_amplitude", "front_index",
                 "front_width", "leading_index", "front_centroid", "front_energy", "contact"):
        assert name in d, name
        assert "units" in d[name].attrs and "long_name" in d[name].attrs
    assert d.u.dims == ("t_snap", "bead") and d.u.attrs["units"] == "m"
    assert d.contact.dims == ("t_contact", "contact_index")
    assert d.sizes["t"] == 5001 and d.t.attrs["units"] == "s"
    np.testing.assert_allclose(d.t_contact, np.arange(1, 11) * 5e-5)
    for key in ("chain_n", "chain_stiffness", "run_dt", "integrator", "granchain_version",
                "status", "diag_wall_time_s", "config_json"):
        assert key in d.attrs, key
    assert json.loads(d.attrs["config_json"])["chain"]["n"] == 120


def test_save_and_load_give_back_an_equal_result(result, tmp_path):
    path = result.save(tmp_path / "run.nc")
    again = gc.load(path)
    assert again == result
    assert again.chain == result.chain and again.run == result.run
    assert again.status == "completed"
    assert list(tmp_path.iterdir()) == [path]  # no temporary file left behind
    mask = os.umask(0)
    os.umask(mask)
    assert path.stat().st_mode & 0o777 == 0o666 & ~mask  # an ordinary file's permissions


def test_save_refuses_to_overwrite_when_asked(result, tmp_path):
    path = result.save(tmp_path / "run.nc")
    with pytest.raises(FileExistsError):
        result.save(path, overwrite=False)


def test_every_parameter_and_variable_carries_cf_units(tmp_path):
    import json

    import granchain as gc

    res = gc.simulate(gc.Chain(n=20), t_end=1e-5, record_contacts=True, contacts_every=1e-6)
    res.save(tmp_path / "r.nc")
    data = gc.load(tmp_path / "r.nc").data
    assert data.attrs["Conventions"] == "CF-1.8"  # scripts/check_cf.py: 0 errors
    units = json.loads(data.attrs["parameter_units"])
    parameters = [k for k in data.attrs if k.startswith(("chain_", "contact_", "excitation_",
                                                         "boundary_", "run_", "diag_"))]
    assert parameters and set(parameters) <= set(units)
    numeric = [k for k in parameters if not isinstance(data.attrs[k], str)]
    switches = ("run_window", "run_record_contacts", "run_flush_subnormals",
                "run_record_maxima", "run_record_dissipation")
    assert all(units[k] for k in numeric if k not in switches), units
    assert units["chain_stiffness"] == "N m-1" and units["chain_density"] == "kg m-3"
    for name in list(data.data_vars) + list(data.coords):
        assert "units" in data[name].attrs, name


def test_same_bits_compares_the_numbers_and_the_configuration_not_the_timing(result):
    again = gc.rerun(result)
    assert again != result  # created at another time, with other wall times
    assert again.same_bits(result) and result.same_bits(again)
    changed = gc.Result(result.data.copy(deep=True))
    changed.data["energy"].values[7] = np.nextafter(changed.data["energy"].values[7], 1.0)
    assert not changed.same_bits(result)
    other = gc.rerun(result, front_threshold=0.02)
    assert not other.same_bits(result)


def test_a_run_is_rerun_from_its_file_with_its_model(tmp_path):
    # a user's initial state is part of the model: stored in the result and in the
    # checkpoint, so that the file alone reruns (and a checkpoint resumes) the same bits
    from granchain.integrate import Simulation

    n = 80
    u0, v0 = np.zeros(n), np.zeros(n)
    v0[3], u0[10] = 0.5, 1e-5
    chain = gc.Chain(n=n, left_end="free")
    kw = dict(t_end=3e-5, dt=1e-8, snapshots=[1.5e-5, 3e-5], integrator="gear5")
    first = gc.simulate(chain, initial=(u0, v0), **kw)
    assert first.data.mass.attrs["units"] == "kg" and first.data.radius.attrs["units"] == "m"
    np.testing.assert_array_equal(first.data.mass.values, np.full(n, chain.mass))
    np.testing.assert_array_equal(first.data.radius.values, np.full(n, chain.radius))
    assert json.loads(first.data.attrs["model_json"])["excitation"] == {"kind": "state"}
    first.save(tmp_path / "first.nc")
    again = gc.rerun(gc.load(tmp_path / "first.nc"))
    for name in ("u", "v", "energy", "front_amplitude"):
        np.testing.assert_array_equal(again.data[name].values, first.data[name].values)
    np.testing.assert_array_equal(again.initial_state[1], v0)
    # stopped after a few segments, checkpointed and resumed: the same result
    sim = Simulation(chain, gc.Run(**kw), initial=(u0, v0))
    received = type("After", (list,), {"k": 2, "__bool__": lambda self: (
        setattr(self, "k", self.k - 1) or self.k < 0)})()
    sim._advance_loop(None, None, 60.0, received)
    assert 0 < sim.step_no < sim.run.n_steps
    sim.save_checkpoint(tmp_path / "c.npz")
    resumed = Simulation.from_checkpoint(tmp_path / "c.npz")
    resumed.advance()
    res = resumed.result()
    np.testing.assert_array_equal(res.data.u.values, first.data.u.values)
    np.testing.assert_array_equal(res.initial_state[0], u0)
    # the wall excitation stores no initial arrays (the model's delta0 says it all)
    plain = gc.simulate(gc.Chain(n=n), t_end=1e-6, dt=1e-8, snapshots=[])
    assert plain.initial_state is None and "u_initial" not in plain.data
    assert gc.rerun(plain).data.energy.equals(plain.data.energy)
