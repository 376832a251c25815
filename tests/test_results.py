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
    parameters = [k for k in data.attrs if k.startswith(("chain_", "run_", "diag_"))]
    assert parameters and set(parameters) <= set(units)
    numeric = [k for k in parameters if not isinstance(data.attrs[k], str)]
    assert all(units[k] for k in numeric if k not in ("run_window", "run_record_contacts",
                                                      "run_flush_subnormals")), units
    assert units["chain_stiffness"] == "N m-1" and units["chain_density"] == "kg m-3"
    for name in list(data.data_vars) + list(data.coords):
        assert "units" in data[name].attrs, name
