"""Configuration: defaults, validation, one-line errors."""

import math

import pytest

import granchain as gc
from granchain.config import load_config


def test_chain_defaults_are_the_papers():
    c = gc.Chain()
    assert (c.n, c.radius, c.density, c.stiffness, c.delta0, c.traction_ratio) == (
        1500, 5e-3, 1.9e3, 1e7, 5e-4, 0.0)
    assert c.mass == pytest.approx(1.9e3 * 4 / 3 * math.pi * 5e-3**3, rel=1e-15)
    assert round(c.sound_speed, 2) == 1002.59
    assert [round(gc.Chain(stiffness=k).sound_speed, 2) for k in (1e8, 1e6)] == [3170.47, 317.05]
    r = gc.Run()
    assert (r.dt, r.t_end, r.integrator) == (1e-8, 1.4e-2, "gear5")
    assert r.snapshot_times == [6e-3, 1e-2, 1.4e-2]
    assert gc.Run(t_end=2e-3).snapshot_times == [2e-3]


@pytest.mark.parametrize("kwargs,fragment", [
    ({"n": 1}, "chain.n"), ({"radius": -1.0}, "chain.radius"),
    ({"radius": math.nan}, "chain.radius"), ({"delta0": 0.011}, "chain.delta0"),
    ({"traction_ratio": 1.5}, "chain.traction_ratio"), ({"stifness": 1.0}, "chain.stiffness"),
    ({"n": 10.5}, "chain.n"), ({"density": "heavy"}, "chain.density"),
])
def test_invalid_chain_gives_one_line_error_naming_the_parameter(kwargs, fragment):
    with pytest.raises(gc.ConfigError) as err:
        gc.Chain(**kwargs)
    msg = str(err.value)
    assert fragment in msg and "\n" not in msg
    assert isinstance(err.value, ValueError)


@pytest.mark.parametrize("kwargs,fragment", [
    ({"dt": 3e-6, "integrator": "gear5", "sample_every": 3e-6, "t_end": 3e-3},
     "stability limit"),
    ({"dt": 1e-5, "integrator": "verlet", "sample_every": 1e-5}, "stability limit"),
    ({"integrator": "euler"}, "run.integrator"), ({"snapshots": [1.0]}, "run.snapshots"),
    ({"sample_every": 1.5e-8}, "run.sample_every"), ({"t_end": math.inf}, "run.t_end"),
])
def test_invalid_run_gives_one_line_error(kwargs, fragment):
    with pytest.raises(gc.ConfigError) as err:
        gc.simulate(gc.Chain(n=10), **kwargs)
    assert fragment in str(err.value) and "\n" not in str(err.value)


def test_toml_file_and_overrides(tmp_path):
    path = tmp_path / "c.toml"
    path.write_text("[chain]\nn = 200\nstiffness = 1e6\n[run]\nintegrator = 'rk4'\n")
    cfg = load_config(path, ["chain.stiffness=1e8", "run.t_end=2e-3"])
    assert (cfg.chain.n, cfg.chain.stiffness, cfg.run.integrator, cfg.run.t_end) == (
        200, 1e8, "rk4", 2e-3)
    path.write_text("[chain\nn = 3")
    with pytest.raises(gc.ConfigError, match="malformed TOML"):
        load_config(path)
    path.write_text("[chian]\nn = 3")
    with pytest.raises(gc.ConfigError, match=r"did you mean \[chain\]"):
        load_config(path)
