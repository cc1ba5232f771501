"""The liquid start of the Rayleigh–Taylor scene (``sr_start="liquid"``, ``jaxpic.scenes._liquid``):
the thermostat holds T, each band is at rest, the twins differ by the seed alone, the lattice has
melted, and bad knobs are refused by name."""

import math

import jax.numpy as jnp
import numpy as np
import pytest

from jaxpic import cli
from jaxpic.diagnostics import TWIN_MAX_RESIDUAL, mode_projection
from jaxpic.grid import Grid
from jaxpic.interp import Shape, gather, stencil
from jaxpic.scenes import rayleigh_taylor
from jaxpic.scenes._liquid import MELT_BAND
from jaxpic.scenes.rayleigh_taylor import hex_lattice_density, hex_loader, seed_nodes

T = 1e-3  # c_s²: melts both lattices of this law (ψ6 ≤ 0.02 in docs/sweeps-and-fits.md #liquid-start)
# quiet-hex's scene and law at half size: 16 × 16, j = 2 / 3 hex lattices, cubic r_eq 1.0, direct
SMALL = dict(nx=16, ny=16, y_int=8.0, y_size=0.5, rho1=hex_lattice_density(2), rho2=hex_lattice_density(3),
             pm_top=6.0, dtype="float64", g=0.1, mode=2, dt=0.05, loader="hex", shape="tsc",
             short_range="cubic", r_eq=1.0, sr_amplitude=0.05, sr_coupling="direct", sr_cross=2.0,
             sr_start="liquid", sr_temperature=T, sr_melt_time=5.0, sr_melt_seed=3)


@pytest.fixture(scope="module")
def twins():
    """The seeded scene (m = 2, 10⁻²) and its unseeded twin (same melt)."""
    with pytest.warns(UserWarning, match="wavelength"):  # m = 2 spans 8 cells: the grid's caveat
        seeded = rayleigh_taylor(**SMALL, amplitude=1e-2)
        plain = rayleigh_taylor(**SMALL, amplitude=0.0)
    return seeded, plain


def _bands(state):
    y = np.asarray(state.x[:, 1])
    return np.clip((y // MELT_BAND).astype(int), 0, int(SMALL["ny"] / MELT_BAND) - 1)


def test_thermostat_holds_the_temperature(twins):
    _, plain = twins
    melt = plain.settings["sr_melt_temperature"]
    # before the last rescale: 10 steps of drift from exactly T. Measured on this melt, T swings
    # by up to 12 % between rescales while the lattice melts (block 4) and by up to 8 % over the
    # last half; here 0.994 T (all), 0.977 (light), 0.994 (heavy). With the draw's rescale alone
    # the light fluid ends at 1.42 T and the heavy one at 0.67 T (all: 0.90): ±15 % tells them apart.
    for fluid in ("all", "light", "heavy"):
        assert abs(melt[fluid] / T - 1) < 0.15, (fluid, melt[fluid])
    # after it, each band is at exactly T (float64 rounding of a mean over ~120 particles)
    v, band = np.asarray(plain.state.v), _bands(plain.state)
    for b in np.unique(band):
        w = v[band == b]
        t_band = 0.5 * np.mean(np.sum((w - w.mean(axis=0)) ** 2, axis=1))
        assert abs(t_band / T - 1) < 1e-12, (b, t_band)


def test_each_band_is_at_rest_after_the_melt(twins):
    _, plain = twins
    v, band = np.asarray(plain.state.v), _bands(plain.state)
    for b in np.unique(band):  # the band mean against the thermal speed √T, to float64 rounding
        assert np.all(np.abs(v[band == b].mean(axis=0)) < 1e-13 * math.sqrt(T)), b


def test_the_twins_differ_by_the_gathered_seed_alone(twins):
    seeded, plain = twins
    assert np.array_equal(np.asarray(seeded.state.x), np.asarray(plain.state.x))  # the same melt
    assert np.array_equal(np.asarray(seeded.state.b), np.asarray(plain.state.b))
    grid = Grid(SMALL["nx"], SMALL["ny"])
    nodes = seed_nodes(grid, mode=2, amplitude=1e-2, y_int=SMALL["y_int"], y_size=SMALL["y_size"])
    x = plain.state.x
    seed = np.asarray(gather(stencil(grid, x, Shape.parse("tsc")), jnp.asarray(nodes), (1.0, -1.0)))
    diff = np.asarray(seeded.state.v - plain.state.v)
    assert np.max(np.abs(diff - seed)) < 1e-12  # rounding of v_thermal + seed (|v| ~ 0.03)
    # the signed cos projection of the difference is the seed's: linear, so the noise cancels to
    # the rounding of two means of |v| ~ 0.03 over 1920 particles (~1e-17); the seed's is positive (v_y ∝ +cos kx),
    # ½⟨q(y)⟩ ≈ 7e-4 for A = 1e-2 (q falls off the interface as sinh), 1e-4 being a loose floor
    a_diff = float(mode_projection(seeded.state, 2, 16.0) - mode_projection(plain.state, 2, 16.0))
    a_seed = float(np.mean(seed[:, 1] * np.cos(2 * math.pi * 2 / 16 * np.asarray(x[:, 0]))))
    assert a_seed > 1e-4 and abs(a_diff - a_seed) < 1e-15


def test_the_melt_leaves_the_lattice_and_loses_no_particle(twins):
    _, plain = twins
    x0, _ = hex_loader(Grid(16, 16), SMALL["rho1"], SMALL["rho2"], SMALL["y_int"], SMALL["y_size"])
    x = np.asarray(plain.state.x)
    assert x.shape == x0.shape and np.all(np.isfinite(x))
    assert np.all((x[:, 0] >= 0) & (x[:, 0] < 16) & (x[:, 1] >= 0) & (x[:, 1] <= 16))
    d = x - x0
    d[:, 0] -= 16 * np.round(d[:, 0] / 16)
    heavy = x0[:, 1] > SMALL["y_int"]
    rms = {"light": math.sqrt(np.mean(np.sum(d[~heavy] ** 2, axis=1))),
           "heavy": math.sqrt(np.mean(np.sum(d[heavy] ** 2, axis=1)))}
    for fluid, a in (("light", 0.5), ("heavy", 1 / 3)):  # lattice spacings, cells
        # the melt's own record (displacement summed every block) against x − x0: the same while
        # no particle moved half a box
        assert abs(plain.settings["sr_melt_rms_displacement"][fluid] - rms[fluid]) < 1e-9
        # Lindemann ratio past 0.3: a solid melts near 0.1–0.15; the full scene reads 0.35 (light)
        # and 0.53 (heavy) at this T and time (docs/sweeps-and-fits.md #liquid-start)
        assert rms[fluid] / a > 0.3, (fluid, rms[fluid] / a)


@pytest.mark.parametrize("over, name", [
    (dict(sr_temperature=0.0), "sr_temperature"), (dict(sr_temperature=float("nan")), "sr_temperature"),
    (dict(sr_temperature=-1e-3), "sr_temperature"),
    (dict(sr_melt_time=-0.5), "sr_melt_time"), (dict(sr_melt_time=0.3), "sr_melt_time"),
    (dict(sr_melt_time=float("inf")), "sr_melt_time"),
    (dict(sr_melt_seed=-1), "sr_melt_seed"), (dict(sr_melt_seed=1.5), "sr_melt_seed"),
    (dict(short_range="none", sr_cross=0.0), "short_range"),
    (dict(scheme="incompressible"), "scheme"), (dict(forces="energy"), "scheme"),
])
def test_bad_knobs_are_refused_by_name(over, name):
    with pytest.raises(ValueError, match=name):
        rayleigh_taylor(**{**SMALL, **over})


def test_an_unfiltered_liquid_is_warned_of_its_self_heating(twins):
    # the paper's pressure lets the liquid heat itself (docs/sweeps-and-fits.md #liquid-heating):
    # the scene says so among its theory caveats, and not once the filter is on
    heats = lambda scene: [c for c in scene.theory["caveats"] if "heats itself" in c]  # noqa: E731
    assert len(heats(twins[0])) == 1 and "pressure_filter='compensated'" in heats(twins[0])[0]
    with pytest.warns(UserWarning, match="wavelength"):
        filtered = rayleigh_taylor(**dict(SMALL, sr_melt_time=0.0), amplitude=0.0,
                                   pressure_filter="compensated")
    assert heats(filtered) == [] and filtered.settings["pressure_filter"] == "compensated"


def test_a_fit_refuses_the_melted_start(twins):
    from jaxpic.growth import balanced_setup

    with pytest.raises(ValueError, match="sr_start='liquid'"):
        balanced_setup(twins[1])


def test_the_cli_reaches_the_liquid_start():
    sets = cli.parse_sets("rayleigh-taylor", rayleigh_taylor,
                          ["sr_start=liquid", "sr_temperature=3e-4", "sr_melt_time=10", "sr_melt_seed=2"])
    assert sets == {"sr_start": "liquid", "sr_temperature": 3e-4, "sr_melt_time": 10.0, "sr_melt_seed": 2}
    assert type(sets["sr_melt_time"]) is float and type(sets["sr_melt_seed"]) is int


def test_jaxpic_run_and_a_sweep_read_a_thermal_start_on_its_unseeded_twin(twins, tmp_path, capsys):
    # The CLI runs the amplitude-0 twin after the seeded run and measures |a − a_twin| (a the
    # seed's cos phase): the file holds both series, the rate is measure_growth's on their
    # difference (recomputed here from the file, to rounding), and the twin's start is the
    # fixture's unseeded scene (the same melt). A sweep member from the same start gets the same
    # twin in its batch: the same series (1e-12, the same compiled step on one device) and rate.
    from jaxpic import io
    from jaxpic.diagnostics import measure_growth

    sets = [a for k, v in SMALL.items() for a in ("--set", f"{k}={v}")] + ["--set", "amplitude=0.03"]
    out = tmp_path / "liquid.h5"
    assert cli.main(["run", "rayleigh-taylor", "--steps", "600", "--out", str(out), "--no-figure",
                     "--no-progress"] + sets) == 0
    assert "unseeded twin" in capsys.readouterr().out
    run = io.read_run(out)
    d, attrs = run["diagnostics"], run["attrs"]
    assert attrs["growth_method"].startswith("twin difference")
    assert d["twin_mode_projection"][0] == pytest.approx(float(mode_projection(twins[1].state, 2, 16.0)), abs=1e-15)
    fit = measure_growth(d["t"], np.abs(d["mode_projection"] - d["twin_mode_projection"]),
                         d["kinetic_energy"], max_residual=TWIN_MAX_RESIDUAL)
    assert attrs["growth_rate"] == pytest.approx(fit["growth_rate"], rel=1e-12)
    # and it is a growth rate of this scene: the small liquid's m = 2 grew at 0.115–0.121 in
    # by-hand twin runs (T 1e-3 and 3e-4, seeds 0.01–0.03), under the continuum theory's 0.152
    # at σ = 0 (the grid's filter and the sharp step take 15–25 % off at λ = 8 cells:
    # docs/sweeps-and-fits.md #sigma0-filter); a single run's noise or a stalled start reads
    # elsewhere
    assert 0.09 < attrs["growth_rate"] < 0.15, attrs["growth_rate"]
    from jaxpic.plot import plot_run  # the figure draws the difference the rate was fitted on

    plot_run(run, tmp_path / "liquid.png")
    assert (tmp_path / "liquid.png").stat().st_size > 10_000
    # a sweep runs the member's twin in its batch and reads the same difference
    from jaxpic import sweep

    r = sweep.sweep(rayleigh_taylor, [{"amplitude": 0.03}], 600, base=SMALL)
    member = r.diagnostics[0]
    np.testing.assert_allclose(member["twin_mode_projection"], d["twin_mode_projection"], rtol=0, atol=1e-12)
    assert r.groups == [[0]] and r.growth[0]["growth_rate"] == pytest.approx(attrs["growth_rate"], rel=1e-9)


def test_running_sigma_reads_the_melted_interfaces_tension(twins):
    # Route (a) on the running interface (jaxpic.liquid_tension): the fixture's flat liquid (χ 2,
    # T 1e-3, g 0.1) under the melt's thermostat for 10 units. On the 32 × 32 scene at this T the
    # labels' part is 0.049 ± 0.003 and the label-free interface's own −0.007, so σ ≈ 0.042
    # (docs/sweeps-and-fits.md #thermal-tension); this 16 × 16 run read 0.041 ± 0.005 (and 0.043
    # from another draw). 0.025–0.06 leaves room for the small scene's noise and tells apart both
    # failures: no labels (−0.009 … −0.011 measured) and the cold mean field (0.11).
    from jaxpic.liquid_tension import running_sigma

    r = running_sigma(twins[1], t_avg=10.0, half_width=3.0)
    assert 0.025 < r["sigma"] < 0.06, r["sigma"]
    assert r["n_blocks"] == 2 and r["sigma_err"] < 0.3 * r["sigma"]
    assert abs(r["temperature"] / T - 1) < 0.1  # the thermostat held (measured 1.000 T)
    assert r["sigma"] == pytest.approx(r["pair"] + r["kinetic"], rel=1e-12)
    # a liquid's bulk has no anisotropy: the same sum over a bulk slab is a fraction of σ
    assert all(abs(b) < 0.5 * r["sigma"] for b in r["bulk"].values()), r["bulk"]


def test_running_sigma_refuses_what_it_cannot_measure(twins):
    from jaxpic.liquid_tension import running_sigma

    with pytest.raises(ValueError, match="amplitude=0"):
        running_sigma(twins[0])  # the seeded twin: not a flat interface
    with pytest.raises(ValueError, match="half_width"):
        running_sigma(twins[1], half_width=5.0)  # y_int 8: the bulk slabs would reach past the wall
    with pytest.raises(ValueError, match="t_avg"):
        running_sigma(twins[1], t_avg=4.0, half_width=3.0)
