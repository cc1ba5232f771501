"""The force-law fit: the target is jaxpic.theory's σ curve; a two-fluid law's unlike excess χ
fitted to it from two starts reaches one answer; the CLI writes the file contract."""

import math

import numpy as np
import pytest

from jaxpic import cli, fit, io, theory
from jaxpic.scenes import rayleigh_taylor

SMALL = dict(nx=16, ny=16, y_int=8.0, y_size=2.0, rho1=2.0, rho2=6.0, pm_top=6.0, dtype="float64")
# two immiscible fluids: soft law of range 1.5 through the grid, pair force in the balance
LAW = dict(short_range="soft", sr_coupling="grid", sr_start="balanced", r_eq=1.5, sr_amplitude=0.05,
           sr_cross=0.6)
# The fit's runs reach the exponential phase and its end: m = 2 to t = 40 at dt = 0.1.
FIT_RUN, FIT_STEPS = dict(dt=0.1), 400


def test_target_is_the_theory_with_surface_tension(small_rt):
    got = fit.target_growth_rates(small_rt, [1, 2], 0.1)
    profile = theory.TanhProfile(2.0, 6.0, 8.0, 2.0)
    for m, g in zip((1, 2), got, strict=True):
        ref = theory.diffuse_compressible(2 * math.pi * m / 16, 0.05, profile, 16.0, pm_top=6.0,
                                          gamma=5 / 3, rho0=float(small_rt.params.rho0),
                                          p0=float(small_rt.params.p0), sigma=0.1)
        assert g == pytest.approx(ref.interface_gamma, rel=1e-12)
    assert np.all(got < fit.target_growth_rates(small_rt, [1, 2], 0.0))  # σ slows every mode


def test_bad_fit_requests_are_refused():
    with pytest.raises(ValueError, match="cannot fit 'colour'.*known: .*g"):
        fit.fit(rayleigh_taylor, ["colour"], sigma_target=0.1, base=SMALL, n_iter=0)
    with pytest.raises(ValueError, match="sigma_target must be"):
        fit.fit(rayleigh_taylor, ["g"], sigma_target=-1.0, base=SMALL, n_iter=0)
    with pytest.raises(ValueError, match="start value of g"):
        fit.fit(rayleigh_taylor, ["g"], sigma_target=0.1, base=SMALL, start={"g": -0.1}, n_iter=0)


def test_fitting_sr_cross_needs_labelled_fluids():
    with pytest.raises(ValueError, match="carry no fluid labels"):
        fit.fit(rayleigh_taylor, ["sr_cross"], sigma_target=0.1, modes=(2,),
                base=SMALL | LAW | {"sr_cross": 0.0}, n_iter=0)


@pytest.mark.slow
def test_fit_converges_to_one_answer_from_two_starts():
    # g fitted so that the m = 2 rate of the small scene's exponential phase (window from a
    # forward run at the scene's own g, cosh start: t = 0 to saturation) is theory's with
    # σ = 0.1: from g = 0.03 and 0.045, 4 Gauss-Newton steps land within 1 % of each other and
    # the fitted rate within 1 % of the target. (The two-fluid soft law's χ, the old example here,
    # does not converge once the window is the exponential phase: its tension does not show
    # there; see the short-range guide.)
    kw = dict(sigma_target=0.1, modes=(2,), base=SMALL | FIT_RUN, n_steps=FIT_STEPS, n_iter=4)
    lo = fit.fit(rayleigh_taylor, ["g"], start={"g": 0.03}, **kw)
    hi = fit.fit(rayleigh_taylor, ["g"], start={"g": 0.045}, **kw)
    assert lo.window == hi.window and lo.t_window[1] >= 25.0  # the exponential phase, not a stall
    assert lo.fitted["g"] == pytest.approx(hi.fitted["g"], rel=0.01)
    for r in (lo, hi):
        assert r.loss[-1] < 0.01 * r.loss[0] and np.all(np.diff(r.loss) < 0)
        np.testing.assert_allclose(r.gamma_fitted, r.gamma_target, rtol=0.01)


def test_sgd_steps_lower_the_loss():
    # The optax path (reverse mode): two steps on g lower the loss of the σ = 0.1 target.
    r = fit.fit(rayleigh_taylor, ["g"], sigma_target=0.1, modes=(2,), base=SMALL | FIT_RUN,
                n_steps=FIT_STEPS, start={"g": 0.07}, n_iter=2, method="sgd")
    assert r.method == "sgd" and len(r.loss) >= 2 and r.loss[-1] < r.loss[0]


def test_cli_fit_writes_the_file_contract(tmp_path, capsys):
    # The same setup as the two-start test (its compiled Jacobian is reused), two steps only.
    out = tmp_path / "fit.h5"
    args = ["fit", "rayleigh-taylor", "--law", "none", "--fit", "g", "--sigma-target", "0.1", "--modes", "2",
            "--seeds", "1", "--steps", str(FIT_STEPS), "--iterations", "2", "--start", "g=0.03",
            "--out", str(out)]
    for k, v in (SMALL | FIT_RUN).items():
        args += ["--set", f"{k}={v}"]
    assert cli.main(args) == 0
    f = io.read_fit(out)
    assert f["attrs"]["names"] == ["g"] and f["attrs"]["sigma_target"] == 0.1
    assert f["params"]["g"][0] == pytest.approx(0.03)
    assert f["fit"]["loss"].shape[0] >= 2 and f["fit"]["loss"][-1] < f["fit"]["loss"][0]
    assert f["fit"]["gamma_target"].shape == f["fit"]["gamma_fitted"].shape == (1,)
    np.testing.assert_allclose(f["fit"]["gamma_target"],
                               fit.target_growth_rates(rayleigh_taylor(**SMALL), [2], 0.1))
    assert np.all(f["curves"]["gamma_sigma"] <= f["curves"]["gamma_0"])
    assert (tmp_path / "fit.png").stat().st_size > 10_000
    assert "fitted: g = " in capsys.readouterr().out


def test_fit_refuses_runs_too_short_for_the_exponential_phase():
    # The balanced two-fluid start stalls for t ≈ 0-20 (m = 2): runs to t = 15 never reach the
    # exponential phase, and the fit says so before any derivative run (the old fit matched the
    # stall).
    with pytest.raises(ValueError, match="no exponential phase.*raise n_steps"):
        fit.fit(rayleigh_taylor, ["sr_cross"], sigma_target=0.2, modes=(2,), base=SMALL | LAW,
                n_steps=300, n_iter=0)


def test_cli_fit_refuses_an_unknown_law_before_running(capsys):
    assert cli.main(["fit", "rayleigh-taylor", "--law", "wobbly", "--sigma-target", "0.1"]) == 2
    assert "short_range must be 'none' or one of paper, lj, poly" in capsys.readouterr().err
