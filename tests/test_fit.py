"""The force-law fit machinery, on the stand-in param g (the short-range laws are not yet in the
scheme): the target is jaxpic.theory's σ curve, two starts reach the same answer, the CLI
writes the file contract."""

import math

import numpy as np
import pytest

from jaxpic import cli, fit, io, theory
from jaxpic.scenes import rayleigh_taylor

SMALL = dict(nx=16, ny=16, y_int=8.0, y_size=2.0, rho1=2.0, rho2=6.0, pm_top=6.0, dtype="float64")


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


@pytest.mark.slow
def test_fit_converges_to_one_answer_from_two_starts(tmp_path):
    # One param g, two modes of the small scene, t = 20 of the linear phase, σ = 0.1: with the
    # gradient steps ~ Gauss–Newton's, 8 steps from g = 0.03 and from 0.07 land within 1 % of
    # each other, and between the two modes' incompressible effective gravities g − σk²/[ρ]
    # (σ acts as a k-dependent g_eff; one g is their compromise).
    kw = dict(sigma_target=0.1, modes=(1, 2), base=SMALL, n_steps=400, n_iter=8)
    lo = fit.fit(rayleigh_taylor, ["g"], start={"g": 0.03}, **kw)
    hi = fit.fit(rayleigh_taylor, ["g"], start={"g": 0.07}, **kw)
    assert lo.window == hi.window
    assert lo.fitted["g"] == pytest.approx(hi.fitted["g"], rel=0.01)
    g_eff = [0.05 - 0.1 * (2 * math.pi * m / 16) ** 2 / 4.0 for m in (1, 2)]
    assert g_eff[1] < lo.fitted["g"] < g_eff[0]
    for r in (lo, hi):
        assert r.loss[-1] < 0.1 * r.loss[0]
        np.testing.assert_allclose(r.gamma_fitted, r.gamma_target, rtol=0.1)


def test_cli_fit_writes_the_file_contract(tmp_path, capsys):
    # The same setup as the two-start test (its compiled gradient is reused), two steps only.
    out = tmp_path / "fit.h5"
    args = ["fit", "rayleigh-taylor", "--sigma-target", "0.1", "--modes", "1,2", "--seeds", "1",
            "--iterations", "2", "--start", "g=0.04", "--out", str(out)]
    for k, v in SMALL.items():
        args += ["--set", f"{k}={v}"]
    assert cli.main(args) == 0
    f = io.read_fit(out)
    assert f["attrs"]["names"] == ["g"] and f["attrs"]["sigma_target"] == 0.1
    assert f["fit"]["loss"].shape == (3,) and f["params"]["g"][0] == pytest.approx(0.04)
    assert f["fit"]["gamma_target"].shape == f["fit"]["gamma_fitted"].shape == (2,)
    np.testing.assert_allclose(f["fit"]["gamma_target"],
                               fit.target_growth_rates(rayleigh_taylor(**SMALL), [1, 2], 0.1))
    assert np.all(f["curves"]["gamma_sigma"] <= f["curves"]["gamma_0"])
    assert (tmp_path / "fit.png").stat().st_size > 10_000
    assert "fitted: g = " in capsys.readouterr().out


def test_cli_fit_refuses_an_unknown_law_before_running(capsys):
    assert cli.main(["fit", "rayleigh-taylor", "--law", "wobbly", "--sigma-target", "0.1"]) == 2
    assert "short_range must be 'none' or one of paper, lj, poly" in capsys.readouterr().err
