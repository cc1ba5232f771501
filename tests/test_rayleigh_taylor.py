"""The paper's Rayleigh–Taylor scene: its perturbation, its quiet equilibrium, its growth rate."""

import math

import numpy as np
import pytest

import jaxpic
from jaxpic import theory
from jaxpic.diagnostics import measure_growth
from jaxpic.interp import deposit, stencil
from jaxpic.scenes import rayleigh_taylor
from jaxpic.scenes.rayleigh_taylor import perturbation
from jaxpic.schemes.adiabatic import grid_acceleration


def test_perturbation_is_divergence_free_and_continuous():
    # eqs. 24–25 with the lower branch of v_fy as +A sinh(ky)/sinh(k y_int) (DESIGN.md):
    # ∇·v = 0 everywhere (spectral in x, fine differences in y) and v continuous at the edges.
    kw = dict(mode=1, amplitude=0.1, y_int=32.0, y_size=4.0, lx=64.0, ly=64.0)
    y = np.linspace(0.0, 64.0, 64001)
    k = 2 * math.pi / 64
    vx_amp, _ = perturbation(np.full_like(y, 16.0), y, **kw)  # sin(kx) = 1 at x = 16
    _, vy_amp = perturbation(np.zeros_like(y), y, **kw)       # cos(kx) = 1 at x = 0
    div = k * vx_amp + np.gradient(vy_amp, y)  # ∂x(sin kx · p) + ∂y(cos kx · q) at x = 0
    assert np.max(np.abs(div[1:-1])) < 1e-5  # 0.1 % of k·A; the differencing error at the edges
    for edge in (30.0, 34.0):
        ye = np.array([edge - 1e-9, edge + 1e-9])
        vx_e, _ = perturbation(np.full(2, 16.0), ye, **kw)
        _, vy_e = perturbation(np.zeros(2), ye, **kw)
        assert abs(vx_e[1] - vx_e[0]) < 1e-9 and abs(vy_e[1] - vy_e[0]) < 1e-9
    assert vy_amp[0] == 0.0 and abs(vy_amp[-1]) < 1e-15  # no flow through the walls
    assert np.all(vy_amp[1:-1] > 0)  # one sign: the interface mode, no sign slip


@pytest.fixture(scope="module")
def paper_scene():
    """The paper's scene at rest (a vanishing perturbation), float64."""
    return rayleigh_taylor(amplitude=1e-9, dtype="float64")


def test_scene_reports_the_compressible_theory(paper_scene):
    # growth_rate is item 3 of jaxpic.theory (diffuse, compressible, B_z), computed here
    # independently from the theory module's own paper defaults; not the classical rate.
    ref = theory.diffuse_compressible(theory.wavenumber(1), pm_top=24.0)
    assert paper_scene.theory["growth_rate"] == pytest.approx(ref.interface_gamma, rel=1e-9)
    assert paper_scene.theory["growth_rate_classical"] == pytest.approx(0.0546, abs=1e-4)


def test_magnetohydrostatic_start_is_quiet(paper_scene):
    scene = paper_scene
    grid = scene.config.grid
    rho = deposit(grid, stencil(grid, scene.state.x, scene.config.shape))
    a = np.asarray(grid_acceleration(scene.config, scene.params, rho, scene.state.b))
    g = float(scene.params.g)
    # total pressure is uniform along x by construction: no x-force at all
    assert np.max(np.abs(a[0])) < 1e-12 * g
    # the row balance is exact; what remains is g (ρ̄/ρ − 1) from the loader's ~2 % x-ripple
    assert np.max(np.abs(a[1].mean(axis=0))) < 2e-3 * g
    assert np.max(np.abs(a[1])) < 0.05 * g
    eq = scene.equilibrium
    assert np.all(eq["bz"] > 0) and eq["density"][-1] > 3 * eq["density"][0]


@pytest.mark.slow
@pytest.mark.parametrize("mode", [1, 2])
def test_growth_rate_within_ten_percent_of_linear_theory(mode):
    # The paper's run at its default resolution (64 x 64, ≈31,500 particles, CIC, dt = 0.05),
    # measured from the seeded mode's own x-harmonic; judged against the exact compressible
    # theory of this scene (jaxpic.theory). The paper was 40 % off.
    scene = rayleigh_taylor(mode=mode)
    result = jaxpic.simulate(scene, 1400, save_every=10, progress=False)
    d = result.diagnostics
    fit = measure_growth(d["t"], d["mode_amplitude"], d["kinetic_energy"])
    assert fit["t_window"][1] > 30  # a real linear phase, not a few points
    assert fit["growth_rate"] == pytest.approx(scene.theory["growth_rate"], rel=0.10)
