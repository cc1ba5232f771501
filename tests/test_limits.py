"""The limits a scene enforces before its first step (``jaxpic.stability``), ``force`` past them,
the energy scheme's adapted defaults on Rayleigh–Taylor, and a run that still goes non-finite:
one line, its file kept and marked incomplete, restarted with a smaller dt.

Each limit is probed on the small RT scene (16², where only the geometry differs from the
paper's) just inside (the scene builds) and just outside (refused, the limit in the message).
The limits themselves were measured on the paper's 64² scene (``benchmarks/limits.py``); the
energy scheme's accuracy with its adapted defaults is ``tests/test_energy_rayleigh_taylor.py``.
"""

import math
import re
import warnings

import numpy as np
import pytest

from jaxpic import cli, io, record
from jaxpic.scenes import rayleigh_taylor, sound_wave
from jaxpic.scenes.rayleigh_taylor import scheme_defaults
from jaxpic.schemes import scheme_class
from jaxpic.stability import (LAYERED_COURANT, LIGHT_PPC, MODE_CELLS, RATIO_MIN, AdaptedDefaults,
                              FLOAT32_TOL, ForcedWarning,
                              LimitError, LimitWarning, check_interface, check_particles,
                              check_precision, check_time_step, theory_caveats)

SMALL = dict(nx=16, ny=16, y_int=8.0, y_size=2.0, rho1=2.0, rho2=6.0, pm_top=6.0, dtype="float64")
SMALL_ARGS = [a for k, v in SMALL.items() for a in ("--set", f"{k}={v}")] + ["--no-progress",
                                                                            "--no-figure"]


def _quiet(**kw):
    """The small scene, its limit warnings (near a limit, by design here) silenced."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", LimitWarning)
        return rayleigh_taylor(**(SMALL | kw))


@pytest.mark.parametrize("shape", ["ngp", "cic", "tsc"])
def test_courant_limit_of_each_shape(shape):
    limit = LAYERED_COURANT["adiabatic", shape]
    base = _quiet(shape=shape)
    c_max = base.settings["courant_number"] / base.settings["dt"]
    inside = _quiet(shape=shape, dt=0.99 * limit / c_max)
    assert inside.settings["courant_limit"] == limit and inside.settings["courant_number"] < limit
    with pytest.raises(LimitError, match=rf"dt = .* Courant number .* > {limit:g}, the limit of the "
                                         rf"adiabatic scheme with shape '{shape}'.*Use dt <= "):
        rayleigh_taylor(**SMALL, shape=shape, dt=1.01 * limit / c_max)


def test_the_energy_schemes_courant_limit(energy_scene):
    limit = LAYERED_COURANT["energy", "tsc"]
    c_max = energy_scene.settings["courant_number"] / energy_scene.settings["dt"]
    # inside: the same check the scene makes (a second relaxed start would cost seconds)
    assert check_time_step(0.99 * limit / c_max, c_max, scheme=energy_scene.config,
                           layered=True)["courant_limit"] == limit
    with pytest.raises(LimitError, match=rf"> {limit:g}, the limit of the energy scheme .* no exponential"):
        rayleigh_taylor(**SMALL, forces="energy", dt=1.01 * limit / c_max)


def test_a_uniform_background_keeps_the_leapfrog_limit():
    assert sound_wave(nx=8, ny=4, ppc_side=1, dt=1.99).settings["courant_limit"] == 2.0


def test_interface_near_a_wall():
    # max(4 cells, 1.25 y_size) from either wall: y_int in [4, 12] on ny = 16 with y_size = 2
    assert _quiet(y_int=4.0).settings["y_int"] == 4.0
    with pytest.warns(LimitWarning, match="4 cells from a wall"):
        check_interface(12.0, 2.0, 16)  # the top wall's edge, as the scene checks it
    for nearer in (3.75, 12.25):
        with pytest.raises(LimitError, match=r"y_int = .* cells from a wall, nearer than .* = 4: .*"
                                             r"Keep y_int in \[4, 12\]"):
            rayleigh_taylor(**SMALL | {"y_int": nearer})
    # a thick layer needs more room: 1.25 y_size = 7.5 cells
    with pytest.raises(LimitError, match=r"= 7\.5: .*thin the layer to y_size <= 5\.6"):
        rayleigh_taylor(**SMALL | {"y_size": 6.0, "y_int": 7.0})


@pytest.mark.parametrize("shape", ["cic", "tsc"])
def test_mode_too_short_for_the_grid(shape):
    shortest = MODE_CELLS[shape]
    longest_mode = math.floor(16 / shortest)  # nx = 16
    assert _quiet(shape=shape, mode=longest_mode).mode == longest_mode
    with pytest.raises(LimitError, match=rf"mode = {longest_mode + 1} has a wavelength of .* shorter "
                                         rf"than the {shortest:g} cells .* Use mode <= {longest_mode}"):
        rayleigh_taylor(**SMALL, shape=shape, mode=longest_mode + 1)


def test_the_light_fluids_particles_and_rows_and_the_density_ratio():
    # SMALL (rho1 = 2, rho2 = 6): its rows lie n_row/(nx rho1) = n_row/32 cells apart; 3 is the
    # limit. Just inside builds (the next test runs SMALL at half its density), just past is refused.
    assert _quiet(n_row=96).settings["n_row"] == 96
    with pytest.raises(LimitError, match=r"n_row = 98 particles a row on nx = 16 puts the light "
                                         r"fluid's rows 3\.06 cells apart .* more than 3: .*Set "
                                         r"n_row <= 96 \(n_row = 32 puts them 1 cell apart\)"):
        rayleigh_taylor(**SMALL, n_row=98)
    # fewer than LIGHT_PPC = 0.5 particles per cell (SMALL scaled down, rows 2 cells apart)
    fewer = SMALL | dict(rho1=0.45, rho2=1.35, pm_top=1.35, n_row=16)
    with pytest.raises(LimitError, match=r"rho1 = 0\.45 loads 0\.45 particles per cell in the light "
                                         r"fluid, fewer than 0\.5: .*Raise rho1 to >= 0\.5 \(rho1, "
                                         r"rho2 and pm_top times 1\.11 keep the physics"):
        rayleigh_taylor(**fewer)
    with pytest.warns(ForcedWarning, match=r"FORCED past a refusal: rho1 = 0\.45"):
        assert rayleigh_taylor(**fewer, force=True).settings["force"]
    # inside, warned (what the scene checks, without building one; the next test runs rho1 = 0.5)
    with pytest.warns(LimitWarning, match=r"rho1 = 0\.5 loads .*\(< 1\): the measured rate is -5 %"):
        check_particles(LIGHT_PPC, 1.5, 16, 16, "adiabatic")
    # the density ratio: 1.5 is warned about, below it is refused
    with pytest.warns(LimitWarning, match=r"rho2/rho1 = 1\.5 \(< 2\): the measured rate is \+4\.7 %"):
        check_particles(2.0, 2.0 * RATIO_MIN, 16, 48, "adiabatic")
    with pytest.raises(LimitError, match=r"rho2/rho1 = 1\.45 is below 1\.5: .*Raise rho2 to >= 3"):
        rayleigh_taylor(**SMALL | dict(rho2=2.9))
    # the θ-scheme's rate degrades with rows past 2.05 cells (what its scene checks, unbuilt)
    with pytest.warns(LimitWarning, match=r"rows 2\.5 cells apart \(> 2\.05\): the incompressible "
                                          r"scheme's measured rate is -13 %"):
        check_particles(2.0, 6.0, 16, 80, "incompressible")


def test_float32_at_a_tolerance_it_cannot_reach_warns():
    # what the θ-scheme's create checks: float32 cannot bring max|div U| below ~7e-7 late in a run
    with pytest.warns(LimitWarning, match=r"tol = 1e-08 with dtype float32: float32 cannot reach it\. "
                                          r".* or tol >= 1e-06"):
        check_precision(np.float32, 1e-8)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_precision(np.float32, FLOAT32_TOL)
        check_precision(np.float64, 1e-12)


def test_force_runs_past_a_refusal_with_a_loud_warning():
    with pytest.warns(ForcedWarning, match="FORCED past a refusal: mode = 5"):
        scene = rayleigh_taylor(**SMALL, mode=5, force=True)
    assert scene.settings["force"] and scene.mode == 5


def test_the_command_line_refuses_before_any_step_and_force_runs(tmp_path, capsys):
    # C = 1.88 > 1.6: refused; forced, it stays finite for 10 steps (non-finite at step 102)
    out = str(tmp_path / "c188.h5")
    args = ["run", "rayleigh-taylor", *SMALL_ARGS, "--set", "dt=0.5", "--steps", "10",
            "--snapshot-every", "10", "--out", out]
    assert cli.main(args) == 2
    captured = capsys.readouterr()
    assert "> 1.6, the limit of the adiabatic scheme" in captured.err
    assert "particles on" not in captured.out  # nothing ran
    assert cli.main([*args, "--force"]) == 0
    assert "WARNING (--force): FORCED past a refusal: dt = 0.5" in capsys.readouterr().err
    assert io.read_run(out)["attrs"]["status"] == "complete"


@pytest.fixture(scope="module")
def energy_scene():
    with pytest.warns(AdaptedDefaults, match=r"takes shape='tsc', nu=0\.5, nu_order=3 \(unset\)"):
        return rayleigh_taylor(**SMALL, forces="energy")


def test_energy_forces_adapt_their_defaults_and_say_so(energy_scene):
    s = energy_scene
    assert s.settings["adapted"] == "shape='tsc', nu=0.5, nu_order=3"
    assert (s.config.shape.value, s.config.nu_order, float(s.params.nu)) == ("tsc", 3, 0.5)
    assert s.settings["shape"] == "tsc" and s.settings["nu"] == 0.5 and s.settings["nu_order"] == 3
    # what the user sets is kept, and the known-bad choice is warned about
    with pytest.warns(LimitWarning, match="CIC gives no growth"):
        chosen = scheme_defaults(scheme_class("energy"), "cic", 0.3, {})
    assert chosen == ("cic", 0.3, {"nu_order": 3}, "nu_order=3")
    assert scheme_defaults(scheme_class("adiabatic"), None, None, {}) == ("cic", 0.0, {}, "")
    assert "adapted" not in _quiet().settings


def test_a_non_finite_run_ends_in_one_line_and_restarts_with_a_smaller_dt(tmp_path, capsys):
    # C = 3.8, past even the leapfrog's 2: non-finite within tens of steps, forced; the retry
    # suggested is 3/4 of the limit, dt = 0.318
    out = str(tmp_path / "blow.h5")
    args = ["run", "rayleigh-taylor", *SMALL_ARGS, "--out", out, "--snapshot-every", "10"]
    assert cli.main([*args, "--set", "dt=1.0", "--steps", "30", "--force"]) == 1
    err = capsys.readouterr().err
    lines = [line for line in err.splitlines() if line.startswith("error:")]
    assert len(lines) == 1 and "Traceback" not in err
    assert re.search(r"non-finite at step \d+ \(t = .*\) in .*particle .*; likely cause: the Courant "
                     r"number c_max dt = 3\.77 is past its limit 1\.6 .* --restart .* --set dt=0\.318",
                     lines[0])
    kept = io.read_run(out)
    status = kept["attrs"]["status"]
    assert status.startswith("incomplete: non-finite at step ") and not kept["attrs"]["complete"]
    sound = [s["step"] for s in kept["snapshots"] if record.sound(s, 0.2)]
    # only --set dt may change on a restart; the refusal names what is allowed
    assert cli.main(["run", "rayleigh-taylor", "--restart", out, "--set", "mode=2", "--no-progress"]) == 2
    assert "may change only dt" in capsys.readouterr().err
    assert cli.main(["run", "rayleigh-taylor", "--restart", out, "--set", "dt=0.2", "--no-progress",
                     "--no-figure"]) == 0
    assert f"continuing from step {sound[-1]}" in capsys.readouterr().out
    done = io.read_run(out)
    assert done["attrs"]["status"] == "complete" and done["attrs"]["restart_step"] == sound[-1]
    assert done["snapshots"][-1]["t"] == pytest.approx(30.0)  # the planned end, at the new dt
    assert all(np.all(np.isfinite(v)) for v in done["diagnostics"].values())


def test_the_theory_says_where_it_is_outside_its_assumptions(tmp_path, capsys):
    assert theory_caveats(2.0, 1, 16, "cic") == []  # SMALL's
    [thin] = theory_caveats(0.5, 1, 16, "cic")
    assert thin.startswith("y_size = 0.5 is thinner than a cell")
    [short] = theory_caveats(2.0, 3, 16, "cic")  # 16/3 = 5.3 cells
    assert short.startswith("mode = 3 has a wavelength of 5.33 cells (< 10)")
    # the run file keeps them and the command line prints them; the light fluid at its least
    # particles per cell (LIGHT_PPC = 0.5: SMALL at a quarter of its density, rows 2 cells apart)
    # runs finite
    out = str(tmp_path / "thin.h5")
    assert cli.main(["run", "rayleigh-taylor", *SMALL_ARGS, "--set", "y_size=0.5", "--set", "rho1=0.5",
                     "--set", "rho2=1.5", "--set", "pm_top=1.5", "--set", "n_row=16", "--steps", "10",
                     "--snapshot-every", "10", "--out", out]) == 0
    assert f"theory caveat: {thin}" in capsys.readouterr().out
    run = io.read_run(out)
    assert run["attrs"]["theory"]["caveats"] == [thin] and run["attrs"]["status"] == "complete"
    assert np.isfinite(run["diagnostics"]["kinetic_energy"]).all()
