"""The liquid's fit (``jaxpic.liquid_tension.fit_cross``, ``jaxpic fit --law liquid``): the root
find on a measured σ(χ), its refusals, and the fit file that ``--law-from`` reads. A real fit is
minutes of runs (``benchmarks/liquid_fit.py``); here σ(χ) is a known curve, so what is checked is
the search and the file contract."""

import json
import math

import numpy as np
import pytest

from jaxpic import cli, fit, io, liquid_tension as lt
from jaxpic.plot import plot_cross_fit


def _liquid(err=0.0015, calls=None):
    """σ(χ) of the shape measured on the recommended liquid (σ(0) −0.0087, σ(1) 0.022, σ(2)
    0.039: concave), with a fixed standard error."""
    def measure(chi):
        if calls is not None:
            calls.append(chi)
        return {"sigma": -0.0087 + 0.0445 * math.log1p(1.2 * chi) / math.log1p(1.2) * 0.69,
                "sigma_err": err, "temperature": 3e-4}
    return measure


def _root(target):
    # the inverse of _liquid's curve
    return math.expm1((target + 0.0087) / (0.0445 * 0.69) * math.log1p(1.2)) / 1.2


@pytest.mark.parametrize("target, start", [(0.03, 2.0), (0.03, 0.5), (0.03, 6.0), (0.012, 2.0), (0.06, 2.0)])
def test_the_fit_finds_the_chi_of_the_target_sigma_from_any_start(target, start):
    r = lt.fit_cross(_liquid(err=0.0), sigma_target=target, start=start, rtol=0.01, max_evals=12)
    assert r.converged and len(r.history) <= 8  # a handful of runs, not a scan
    got = _liquid(err=0.0)(r.fitted)["sigma"]
    assert abs(got / target - 1) <= 0.01  # rtol, as asked
    assert r.fitted == pytest.approx(_root(target), rel=0.05)


def test_two_starts_reach_one_law():
    # from below and above the root, with the liquid's noise level as the stop: the two fitted χ
    # agree to within what one standard error of σ moves χ (dσ/dχ ≈ 0.013 at χ ≈ 1.4: 0.0015 →
    # 0.12 in χ, 8 %)
    a = lt.fit_cross(_liquid(), sigma_target=0.03, start=0.7)
    b = lt.fit_cross(_liquid(), sigma_target=0.03, start=4.0)
    assert a.converged and b.converged
    assert abs(a.fitted / b.fitted - 1) < 0.16 and abs(a.fitted / _root(0.03) - 1) < 0.1


def test_the_fit_stops_at_the_noise_floor_and_says_when_it_did_not_converge():
    calls = []
    r = lt.fit_cross(_liquid(err=0.004, calls=calls), sigma_target=0.03, start=1.3, rtol=0.001)
    assert r.converged and len(calls) == 1  # σ(1.3) = 0.0280, within one standard error 0.004
    r = lt.fit_cross(_liquid(err=0.0), sigma_target=0.03, start=0.01, rtol=1e-9, max_evals=3)
    assert not r.converged and len(r.history) == 3
    assert r.fitted == r.history[np.argmin(np.abs(r.sigma - 0.03))]  # the closest run


def test_a_target_out_of_reach_or_a_bad_start_is_refused_by_name():
    with pytest.raises(ValueError, match="out of this law's reach"):
        lt.fit_cross(_liquid(err=0.0), sigma_target=0.5, start=2.0, chi_max=20.0, max_evals=20)
    for bad in (0.0, -0.01, float("nan")):
        with pytest.raises(ValueError, match="sigma_target"):
            lt.fit_cross(_liquid(), sigma_target=bad, start=2.0)
    with pytest.raises(ValueError, match="start value of sr_cross"):
        lt.fit_cross(_liquid(), sigma_target=0.03, start=0.0)


def test_the_fit_file_carries_the_liquid_to_another_scene(tmp_path):
    r = lt.fit_cross(_liquid(), sigma_target=0.03, start=2.0)
    settings = {k: v for k, v in (lt.LIQUID_SCENE | lt.LIQUID_LAW).items()}
    path = io.write_cross_fit(tmp_path / "fit.h5", r, {"scene": "rayleigh-taylor", "law": "cubic",
                                                        "settings": json.dumps(settings)})
    f = io.read_fit(path)
    assert f["attrs"]["route"] == "virial" and f["fitted"]["sr_cross"] == r.fitted
    np.testing.assert_array_equal(f["fit"]["sigma"], r.sigma)
    law = fit.law_from_file(path, "rayleigh-taylor")
    # the law, its liquid start and what its σ was measured with; not the fit's scene
    for k in ("short_range", "r_eq", "sr_amplitude", "sr_coupling", "sr_start", "sr_temperature",
              "sr_melt_time", "pressure_filter", "shape"):
        assert law.knobs[k] == (lt.LIQUID_SCENE | lt.LIQUID_LAW)[k], k
    assert law.knobs["sr_cross"] == r.fitted and not set(law.knobs) & {"nx", "rho2", "g", "loader"}
    # a scene that takes no pressure filter gets the law without it, and says so
    cap = fit.law_from_file(path, "capillary-wave")
    assert "pressure_filter" in cap.skipped and "pressure_filter" not in cap.knobs
    assert plot_cross_fit(f, tmp_path / "fit.png") and (tmp_path / "fit.png").stat().st_size > 0


@pytest.mark.parametrize("extra, message", [
    (["--modes", "2"], "--modes"), (["--method", "sgd"], "--method"), (["--fit", "r_eq"], "sr_cross only"),
    (["--set", "amplitude=0.01"], "flat"), (["--start", "r_eq=1.2"], "sr_cross only"),
])
def test_jaxpic_fit_of_the_liquid_refuses_the_growth_fits_options(extra, message, capsys):
    assert cli.main(["fit", "rayleigh-taylor", "--sigma-target", "0.03", *extra]) == 2
    assert message in capsys.readouterr().err


def test_jaxpic_fit_of_the_liquid_fits_on_the_rayleigh_taylor_scene_only(capsys):
    assert cli.main(["fit", "laplace-drop", "--sigma-target", "0.03"]) == 2
    assert "--law-from" in capsys.readouterr().err
