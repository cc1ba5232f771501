"""The command line and the HDF5 file contract."""

import numpy as np
import pytest

from jaxpic import cli, io


def test_unknown_parameter_is_refused_before_running(capsys):
    assert cli.main(["run", "rayleigh-taylor", "--set", "colour=red", "--no-progress"]) == 2
    err = capsys.readouterr().err
    assert "unknown parameter 'colour'" in err and "mode" in err


@pytest.mark.parametrize("item, words", [
    ("mode=two", "parameter 'mode' needs a int"),
    ("shape=quadratic", "shape must be one of ngp, cic, tsc"),
    ("nu=1.5", "nu must lie in [0, 1]"),
    ("dtype=float16", "dtype must be one of float32, float64"),
    ("rho2=1", "rho2 must exceed rho1"),
])
def test_bad_values_name_the_parameter(capsys, item, words):
    assert cli.main(["run", "rayleigh-taylor", "--set", item, "--no-progress"]) == 2
    assert words in capsys.readouterr().err


def test_run_writes_the_file_contract(tmp_path, capsys):
    out = tmp_path / "rt.h5"
    args = ["run", "rayleigh-taylor", "--out", str(out), "--steps", "200", "--no-progress",
            "--snapshot-every", "100"]
    for item in ("nx=16", "ny=16", "y_int=8", "y_size=2", "rho1=2", "rho2=6", "pm_top=6", "mode=1",
                 "dtype=float64", "amplitude=0.02"):
        args += ["--set", item]
    assert cli.main(args) == 0
    assert (tmp_path / "rt.png").stat().st_size > 10_000
    run = io.read_run(out)
    d, a = run["diagnostics"], run["attrs"]
    for name in ("t", "kinetic_energy", "thermal_energy", "magnetic_energy", "potential_energy",
                 "total_energy", "momentum_x", "momentum_y", "mass", "mode_amplitude"):
        assert d[name].shape == (21,)
    np.testing.assert_allclose(d["mass"], d["n_particles"], rtol=1e-12)
    assert a["growth_rate_theory"] == a["theory"]["growth_rate"] and a["settings"]["nx"] == 16
    assert a["growth_rate_theory"] < a["growth_rate_classical"]  # the diffuse profile is slower
    assert 0 <= a["growth_rate_spread"] < a["growth_rate"]
    assert a["params"]["g"] == pytest.approx(0.05) and a["config"]["shape"] == "cic"
    assert set(run["equilibrium"]) >= {"y", "density", "pressure", "bz"}
    assert [s["step"] for s in run["snapshots"]] == [0, 100, 200]
    assert run["snapshots"][-1]["positions"].shape == (int(a["settings"]["n_particles"]), 2)
    assert "growth rate" in capsys.readouterr().out
