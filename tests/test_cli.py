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


def test_no_figure_and_figure_together_are_refused(capsys):
    assert cli.main(["run", "rayleigh-taylor", "--no-figure", "--figure", "rt.png"]) == 2
    assert "--no-figure and --figure" in capsys.readouterr().err


def test_a_missing_or_foreign_file_is_refused_by_name(tmp_path, capsys):
    # plot, convert and a restart of a file that is not there, or not HDF5, say so in one line
    # (rc 2), not in a traceback
    missing, text = str(tmp_path / "none.h5"), tmp_path / "notes.txt"
    text.write_text("not a run")
    for argv in (["plot", missing], ["convert", missing],
                 ["run", "rayleigh-taylor", "--restart", missing, "--no-progress"], ["plot", str(text)]):
        assert cli.main(argv) == 2
        err = capsys.readouterr().err
        assert err.startswith("error: ") and ("no such" in err or "not an HDF5" in err), (argv, err)


def test_run_writes_the_file_contract(tmp_path, capsys):
    out = tmp_path / "rt.h5"
    # to t = 30 (dt = 0.1): the seeded mode grows by e^1.6, a measurable exponential phase
    args = ["run", "rayleigh-taylor", "--out", str(out), "--steps", "300", "--no-progress",
            "--snapshot-every", "100"]
    for item in ("nx=16", "ny=16", "y_int=8", "y_size=2", "rho1=2", "rho2=6", "pm_top=6", "mode=1",
                 "dtype=float64", "amplitude=0.02", "dt=0.1"):
        args += ["--set", item]
    assert cli.main(args) == 0
    assert (tmp_path / "rt.png").stat().st_size > 10_000
    run = io.read_run(out)
    d, a = run["diagnostics"], run["attrs"]
    for name in ("t", "kinetic_energy", "thermal_energy", "magnetic_energy", "potential_energy",
                 "total_energy", "momentum_x", "momentum_y", "mass", "mode_amplitude"):
        assert d[name].shape == (31,)
    np.testing.assert_allclose(d["mass"], d["n_particles"], rtol=1e-12)
    assert a["growth_rate_theory"] == a["theory"]["growth_rate"] and a["settings"]["nx"] == 16
    assert a["growth_rate_theory"] < a["growth_rate_classical"]  # the diffuse profile is slower
    assert 0 <= a["growth_rate_spread"] < a["growth_rate"] and a["growth_efolds"] > 1.0
    assert a["growth_rate"] == pytest.approx(a["growth_rate_theory"], rel=0.1)
    assert a["params"]["g"] == pytest.approx(0.05) and a["config"]["shape"] == "cic"
    assert set(run["equilibrium"]) >= {"y", "density", "pressure", "bz"}
    assert [s["step"] for s in run["snapshots"]] == [0, 100, 200, 300]
    assert run["snapshots"][-1]["positions"].shape == (int(a["settings"]["n_particles"]), 2)
    assert "growth rate" in capsys.readouterr().out


SMALL = ["--set", "nx=16", "--set", "ny=16", "--set", "y_int=8", "--set", "y_size=2",
         "--set", "rho1=2", "--set", "rho2=6", "--set", "pm_top=6", "--set", "dtype=float64",
         "--no-progress", "--no-figure"]


def test_help_set_gives_meaning_and_unit_of_every_parameter(capsys):
    from jaxpic.scenes import SCENES, describe_parameters, scene_parameters

    for name, fn in SCENES.items():
        undocumented = set(scene_parameters(fn)) - set(describe_parameters(fn))
        assert not undocumented, (name, undocumented)
    assert cli.main(["run", "rayleigh-taylor", "--help-set"]) == 0
    out = capsys.readouterr().out
    assert "g = 0.05" in out and "c_s²/Δ" in out and "dt = 0.05" in out and "Δ/c_s" in out


@pytest.mark.parametrize("target", ["/proc/no/such/dir/rt.h5", "{tmp}"])
def test_unwritable_out_is_refused_before_running(tmp_path, capsys, target):
    out = target.format(tmp=tmp_path)  # a path under /proc cannot be made; a directory is no file
    assert cli.main(["run", "rayleigh-taylor", "--out", out, "--steps", "10", *SMALL]) == 2
    captured = capsys.readouterr()
    assert "--out" in captured.err and "particles on" not in captured.out  # nothing ran


def test_steps_not_a_multiple_of_save_every_are_honoured_exactly(tmp_path):
    out = tmp_path / "one.h5"
    assert cli.main(["run", "rayleigh-taylor", "--out", str(out), "--steps", "13", *SMALL]) == 0
    run = io.read_run(out)
    np.testing.assert_allclose(run["diagnostics"]["t"], [0.0, 0.5, 0.65], rtol=1e-12)
    assert run["snapshots"][-1]["step"] == 13 and run["attrs"]["n_steps"] == 13


def _same_run(a, b):
    for key, value in a["diagnostics"].items():
        assert np.array_equal(value, b["diagnostics"][key]), key
    assert [s["step"] for s in a["snapshots"]] == [s["step"] for s in b["snapshots"]]
    for key, value in a["snapshots"][-1]["state"].items():
        assert np.array_equal(value, b["snapshots"][-1]["state"][key]), key


def test_restart_continues_to_the_bit(tmp_path, monkeypatch):
    whole, part = tmp_path / "whole.h5", tmp_path / "part.h5"
    common = ["--snapshot-every", "50", *SMALL]
    assert cli.main(["run", "rayleigh-taylor", "--out", str(whole), "--steps", "200", *common]) == 0
    # (a) a run that ended at step 100, asked to go on to 200
    assert cli.main(["run", "rayleigh-taylor", "--out", str(part), "--steps", "100", *common]) == 0
    cont = tmp_path / "cont.h5"
    assert cli.main(["run", "rayleigh-taylor", "--restart", str(part), "--steps", "200",
                     "--out", str(cont), "--no-progress", "--no-figure"]) == 0
    a, b = io.read_run(whole), io.read_run(cont)
    _same_run(a, b)
    assert b["attrs"]["restart_step"] == 100 and b["attrs"]["complete"]
    # (b) a run stopped after its second checkpoint: the partial file on disk continues to the bit
    stopped = tmp_path / "stopped.h5"
    real_write, writes = io.write_run, []

    def write_then_stop(*args, **kw):
        real_write(*args, **kw)
        writes.append(args[0])
        if len(writes) == 2:
            raise KeyboardInterrupt

    monkeypatch.setattr(io, "write_run", write_then_stop)
    with pytest.raises(KeyboardInterrupt):
        cli.main(["run", "rayleigh-taylor", "--out", str(stopped), "--steps", "200",
                  "--checkpoint-every", "0", *common])
    monkeypatch.setattr(io, "write_run", real_write)
    partial = io.read_run(stopped)
    assert not partial["attrs"]["complete"] and partial["snapshots"][-1]["step"] == 100
    assert cli.main(["run", "rayleigh-taylor", "--restart", str(stopped), "--no-progress",
                     "--no-figure"]) == 0
    _same_run(a, io.read_run(stopped))
    assert cli.main(["run", "rayleigh-taylor", "--restart", str(stopped), "--no-progress"]) == 2
    assert cli.main(["run", "rayleigh-taylor", "--restart", str(stopped), "--steps", "300",
                     "--set", "g=0.1", "--no-progress"]) == 2  # the physics is the file's


def test_restart_with_the_short_range_force_continues_to_the_bit(tmp_path):
    # The neighbour list (idx, reference positions, rebuild count) is part of the state, so a
    # continued liquid drop rebuilds its list at the same steps and sums pairs in the same order.
    # Sub-cycled (sr_substeps = 2: the list also updated between the substeps), which n = 1, the
    # plain step to the bit (tests/test_substeps.py), is a special case of. Skin 0.04, so that
    # the list is rebuilt after the restart (the default 0.2 is not, in 40 steps).
    whole, part = tmp_path / "whole.h5", tmp_path / "part.h5"
    common = ["--set", "dtype=float64", "--set", "sr_substeps=2", "--set", "sr_skin=0.04",
              "--snapshot-every", "20", "--no-progress", "--no-figure"]
    assert cli.main(["run", "liquid-drop", "--out", str(whole), "--steps", "40", *common]) == 0
    assert cli.main(["run", "liquid-drop", "--out", str(part), "--steps", "20", *common]) == 0
    assert cli.main(["run", "liquid-drop", "--restart", str(part), "--steps", "40", "--no-progress",
                     "--no-figure"]) == 0
    a, b = io.read_run(whole), io.read_run(part)
    assert "neighbors/idx" in a["snapshots"][-1]["state"] and a["attrs"]["settings"]["sr_substeps"] == 2
    assert a["diagnostics"]["neighbor_rebuilds"][-1] > a["diagnostics"]["neighbor_rebuilds"][2]
    _same_run(a, b)


def test_restart_after_a_list_reallocation_continues_to_the_bit(tmp_path):
    # Eq. 26 on a 16 x 16 RT box clumps at once: the list overflows in steps 20-30 and simulate
    # reallocates it (capacity 55 -> 82). The snapshot at step 30 holds the bigger list and its
    # cell capacity; the restart takes both and continues as the uninterrupted run does.
    whole, part = tmp_path / "whole.h5", tmp_path / "part.h5"
    common = ["--set", "nx=16", "--set", "ny=16", "--set", "y_int=8.0", "--set", "y_size=2.0",
              "--set", "pm_top=6.0", "--set", "short_range=paper", "--set", "dtype=float64",
              "--save-every", "10", "--snapshot-every", "10", "--no-progress", "--no-figure"]
    assert cli.main(["run", "rayleigh-taylor", "--out", str(whole), "--steps", "40", *common]) == 0
    assert cli.main(["run", "rayleigh-taylor", "--out", str(part), "--steps", "30", *common]) == 0
    stored = io.read_run(part)["snapshots"][-1]["state"]
    assert stored["neighbors/idx"].shape[1] > 55  # reallocated before the snapshot
    assert cli.main(["run", "rayleigh-taylor", "--restart", str(part), "--steps", "40",
                     "--no-progress", "--no-figure"]) == 0
    _same_run(io.read_run(whole), io.read_run(part))
    assert not list(tmp_path.glob("*.png"))  # --no-figure: the files, no figure


def test_a_run_without_exponential_phase_says_so(tmp_path, capsys):
    # A seed of 4 c_s on the small scene is past the linear range from the start: the mode never
    # grows. The CLI reports no rate (not a "-100 %"), says why, and the file records it.
    out = tmp_path / "nl.h5"
    args = ["run", "rayleigh-taylor", "--out", str(out), "--steps", "200", "--no-progress", "--no-figure"]
    for item in ("nx=16", "ny=16", "y_int=8", "y_size=2", "rho1=2", "rho2=6", "pm_top=6", "mode=1",
                 "dtype=float64", "amplitude=4"):
        args += ["--set", item]
    assert cli.main(args) == 0
    text = capsys.readouterr().out
    assert "growth rate: not measured, no exponential phase" in text and "nonlinear" in text
    assert "measured/theory" not in text
    a = io.read_run(out)["attrs"]
    assert "growth_rate" not in a and a["growth_status"].startswith("no exponential phase")
