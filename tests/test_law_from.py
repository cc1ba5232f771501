"""A fitted pair law carried to another scene: ``jaxpic run SCENE --law-from FIT.h5`` and
``jaxpic.fit.law_from``. The fit file is written by ``io.write_fit`` from a hand-made result (a
real fit takes minutes); what is checked is the file contract: the fit's settings, then the
fitted values, then ``--set``, each on top of the one before, and the refusals."""

import json

import h5py
import numpy as np
import pytest

from jaxpic import cli, fit, io
from jaxpic.scenes import rayleigh_taylor

# the fit's scene (16 x 16) and its law: two-fluid soft through the grid, balanced start
FIT_SETTINGS = dict(nx=16, ny=16, y_int=8.0, y_size=2.0, rho1=2.0, rho2=6.0, pm_top=6.0, dtype="float64",
                    short_range="soft", sr_coupling="grid", sr_start="balanced", r_eq=1.5,
                    sr_amplitude=0.05, sr_cross=0.6)
FITTED = 0.8261234567891234  # a value no default has: it must arrive to the last bit
# another size and density ratio than the fit's
OTHER = ["--set", "nx=20", "--set", "ny=20", "--set", "y_int=10", "--set", "y_size=2",
         "--set", "rho1=2", "--set", "rho2=5", "--set", "pm_top=6", "--set", "dtype=float64"]


def _write_fit(path, *, law="soft", names=("sr_cross",), fitted=(FITTED,), settings=FIT_SETTINGS):
    result = fit.FitResult(
        names=list(names), method="gauss-newton", start={n: 0.6 for n in names},
        fitted=dict(zip(names, fitted, strict=True)), loss=np.array([1e-2, 1e-4]),
        history={n: np.array([0.6, v]) for n, v in zip(names, fitted, strict=True)},
        modes=np.array([1, 2]), k=np.array([0.39, 0.79]), gamma_target=np.array([0.06, 0.07]),
        gamma_start=np.array([0.061, 0.072]), gamma_fitted=np.array([0.06, 0.07]),
        gamma_seed_spread=np.zeros(2), window=(5, 30), t_window=(5.0, 30.0), sigma_target=0.2)
    return io.write_fit(path, result, {"scene": "rayleigh-taylor", "law": law,
                                       "settings": json.dumps(settings)})


@pytest.fixture(scope="module")
def fit_file(tmp_path_factory):
    return _write_fit(tmp_path_factory.mktemp("fit") / "fit.h5")


def test_law_from_is_the_fits_law_with_the_fitted_values_on_top(fit_file):
    knobs = fit.law_from(fit_file)
    assert knobs["sr_cross"] == FITTED  # fitted, over the fit's --set sr_cross=0.6
    for k in ("short_range", "sr_coupling", "sr_start", "r_eq", "sr_amplitude"):
        assert knobs[k] == FIT_SETTINGS[k]
    assert knobs["sr_cut"] == 2.0  # unset in the fit: its scene's default
    assert not set(knobs) & {"nx", "dtype", "rho2"}  # the fit's scene is not carried, its law is
    kw = fit.law_from(fit_file, rayleigh_taylor) | {"sr_start": "paper"}  # a notebook's own keyword on top
    scene = rayleigh_taylor(nx=20, ny=20, y_int=10.0, y_size=2.0, rho1=2.0, rho2=5.0, pm_top=6.0,
                            dtype="float64", **kw)
    assert float(scene.params.sr.sr_cross) == FITTED and float(scene.params.sr.r_eq) == 1.5
    assert scene.state.species is not None


def _planned(monkeypatch, args):
    """The scene ``jaxpic run`` would run (``run_scene`` replaced: nothing is stepped)."""
    got = {}
    monkeypatch.setattr(cli, "run_scene", lambda scene, **kw: got.setdefault("scene", scene) and 0)
    assert cli.main(["run", *args, "--no-progress", "--no-figure", "--steps", "1"]) == 0
    return got["scene"]


def test_run_with_law_from_applies_the_law_and_set_goes_on_top(fit_file, tmp_path, monkeypatch, capsys):
    out = str(tmp_path / "run.h5")
    scene = _planned(monkeypatch, ["rayleigh-taylor", "--law-from", str(fit_file), *OTHER, "--out", out])
    printed = capsys.readouterr().out
    assert f"law from {fit_file} (fit of rayleigh-taylor to sigma = 0.2)" in printed
    assert "sr_cross = 0.826123" in printed and "fitted: sr_cross" in printed
    sr = scene.params.sr
    assert (float(sr.sr_cross), float(sr.r_eq), float(sr.sr_amplitude)) == (FITTED, 1.5, 0.05)
    assert scene.settings["nx"] == 20 and scene.settings["rho2"] == 5.0  # the scene's, not the fit's
    assert scene.settings["sr_start"] == "balanced" and scene.config.sr_coupling == "grid"
    rec = scene.settings["law_from"]
    assert rec["path"] == str(fit_file) and rec["knobs"]["sr_cross"] == FITTED and rec["fitted"] == ["sr_cross"]

    scene = _planned(monkeypatch, ["rayleigh-taylor", "--law-from", str(fit_file), *OTHER, "--set", "sr_cross=0.5",
                                   "--set", "sr_start=paper", "--out", out])
    assert "--set on top: sr_cross = 0.5, sr_start = paper" in capsys.readouterr().out
    assert float(scene.params.sr.sr_cross) == 0.5 and float(scene.params.sr.sr_amplitude) == 0.05
    assert scene.settings["sr_start"] == "paper"
    assert scene.settings["law_from"]["overridden"] == {"sr_cross": 0.5, "sr_start": "paper"}

    # the run file records it, and a restart rebuilds the same law from the file alone (the
    # file is written from the unstepped start: what is checked is the settings, not a run)
    from jaxpic.record import Result, resume, snapshot

    first = Result(diagnostics={"t": np.zeros(1)}, snapshots=[snapshot(scene.config, scene.state)],
                   state=scene.state)
    io.write_run(out, scene, first, {"n_steps": 1, "t_end": 0.1, "save_every": 1, "snapshot_every": 1})
    assert io.read_run(out)["attrs"]["params"]["sr_cross"] == 0.5
    again, _, _ = resume(out)
    assert again.settings["law_from"] == scene.settings["law_from"]
    assert float(again.params.sr.sr_cross) == 0.5 and again.settings["r_eq"] == 1.5


def test_refusals_name_the_file_the_scene_and_the_knob(fit_file, tmp_path, capsys):
    def refused(*args):
        assert cli.main(["run", *args, "--steps", "1", "--out", str(tmp_path / "x.h5")]) == 2
        return capsys.readouterr().err

    text = tmp_path / "notes.h5"
    text.write_text("not hdf5")
    assert "not a readable HDF5 file" in refused("rayleigh-taylor", "--law-from", str(text))
    run = tmp_path / "run.h5"
    with h5py.File(run, "w") as f:
        f.attrs["scene"] = "rayleigh-taylor"
    err = refused("rayleigh-taylor", "--law-from", str(run))
    assert str(run) in err and "is not a fit file" in err
    stand_in = _write_fit(tmp_path / "g.h5", law="none", names=("g",), fitted=(0.04,),
                          settings={"nx": 16})
    err = refused("rayleigh-taylor", "--law-from", str(stand_in))
    assert "has no pair law (law none" in err and "fitted g" in err
    err = refused("sound-wave", "--law-from", str(fit_file))
    assert str(fit_file) in err and "scene sound-wave takes no pair law" in err
    err = refused("crystal", "--law-from", str(fit_file))
    assert "scene crystal has no knob 'sr_cross'" in err and str(fit_file) in err
    err = refused("rayleigh-taylor", "--law-from", str(fit_file), "--restart", str(run))
    assert "--law-from builds a new run" in err
    with pytest.raises(ValueError, match="scene sound-wave takes no pair law"):
        fit.law_from(fit_file, "sound-wave")
