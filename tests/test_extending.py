"""Adding a scheme (or a pair law) is one new file and one registration.

The toy scheme below (explicit Euler on the adiabatic scheme's grid forces, with a knob of its
own) is all the code there is: it registers itself by name, and the Rayleigh–Taylor scene runs
under it through ``simulate``, ``jaxpic run --set scheme=euler`` and a restart, with no file of
the package changed (the last test checks that the package never names it). A pair law is
the same: one ``AbstractPairLaw`` and one ``register_law``, and ``short_range=NAME`` reaches it.
"""

import dataclasses
import pathlib
from typing import ClassVar

import equinox as eqx
import jax
import numpy as np
import pytest

import jax.numpy as jnp

import jaxpic
from jaxpic import cli, io, neighbors
from jaxpic.forces import short_range as sr
from jaxpic.forces.pressure import PARITY
from jaxpic.interp import deposit, gather, stencil
from jaxpic.schemes import AbstractParticleScheme, PICState, register
from jaxpic.schemes.kernels import grid_acceleration, pair_accelerations, reflect_and_wrap


@register("euler")
class ExplicitEuler(AbstractParticleScheme):
    """Explicit Euler on the paper's grid forces, ``substeps`` sub-steps of Δt/substeps per step:
    x ← x + τ v, v ← v + τ a(x). B_z stays as loaded (no induction): a toy, not a scheme to use."""

    substeps: int = eqx.field(static=True, default=1)

    KNOBS: ClassVar[dict] = {"substeps": 1}
    KNOB_DOCS: ClassVar[dict] = {"substeps": "explicit Euler sub-steps per step (>= 1)"}

    @classmethod
    def create(cls, setup, dtype, *, substeps=1):
        if not (isinstance(substeps, int) and substeps >= 1):
            raise ValueError(f"substeps must be an integer >= 1; got {substeps!r}.")
        scheme, params = super().create(setup, dtype)
        return dataclasses.replace(scheme, substeps=substeps), params

    def step(self, state, params):
        tau = params.dt / self.substeps
        x, v = state.x, state.v
        for _ in range(self.substeps):
            st = stencil(self.grid, x, self.shape)
            a = gather(st, grid_acceleration(self, params, deposit(self.grid, st), state.b), PARITY)
            x, v = reflect_and_wrap(self.grid, x + tau * v, v + tau * a)
        return PICState(x=x, v=v, b=state.b, t=state.t + params.dt, step=state.step + 1)


SMALL = ["--set", "nx=16", "--set", "ny=16", "--set", "y_int=8.0", "--set", "y_size=2.0",
         "--set", "pm_top=6.0", "--set", "dtype=float64"]


def test_the_toy_scheme_runs_the_rayleigh_taylor_scene_through_simulate():
    scene = jaxpic.scenes.rayleigh_taylor(scheme="euler", substeps=2, nx=16, ny=16, y_int=8.0,
                                          y_size=2.0, pm_top=6.0, dtype="float64")
    assert isinstance(scene.scheme, ExplicitEuler) and scene.scheme.substeps == 2
    assert scene.settings["scheme"] == "euler" and scene.settings["substeps"] == 2
    result = jaxpic.simulate(scene, 20, save_every=5, progress=False)
    d = result.diagnostics
    assert len(d["t"]) == 5 and np.all(np.isfinite(d["total_energy"]))
    np.testing.assert_allclose(d["mass"], scene.state.x.shape[0], rtol=1e-12)
    # the driver runs exactly the scheme's own step
    final, _ = jax.jit(jaxpic.trajectory(scene.scheme.step, 20))(scene.state, scene.params)
    assert np.array_equal(np.asarray(final.x), np.asarray(result.state.x))
    with pytest.raises(ValueError, match="substeps=2 is a knob of the euler scheme"):
        jaxpic.scenes.rayleigh_taylor(substeps=2)
    with pytest.raises(ValueError, match="substeps must be an integer >= 1"):
        jaxpic.scenes.rayleigh_taylor(scheme="euler", substeps=0)


def test_the_toy_scheme_runs_from_the_command_line_and_restarts_to_the_bit(tmp_path, capsys):
    whole, part = tmp_path / "whole.h5", tmp_path / "part.h5"
    common = [*SMALL, "--set", "scheme=euler", "--set", "substeps=2", "--save-every", "5",
              "--snapshot-every", "10", "--no-progress", "--no-figure"]
    assert cli.main(["run", "rayleigh-taylor", "--out", str(whole), "--steps", "20", *common]) == 0
    assert cli.main(["run", "rayleigh-taylor", "--out", str(part), "--steps", "10", *common]) == 0
    assert cli.main(["run", "rayleigh-taylor", "--restart", str(part), "--steps", "20",
                     "--no-progress", "--no-figure"]) == 0
    a, b = io.read_run(whole), io.read_run(part)
    assert a["attrs"]["config"]["scheme"] == "euler" and a["attrs"]["config"]["substeps"] == 2
    for key, value in a["diagnostics"].items():
        assert np.array_equal(value, b["diagnostics"][key]), key
    for key, value in a["snapshots"][-1]["state"].items():
        assert np.array_equal(value, b["snapshots"][-1]["state"][key]), key
    assert cli.main(["run", "rayleigh-taylor", "--help-set"]) == 0
    assert "substeps = 1" in capsys.readouterr().out


def test_no_file_of_the_package_names_the_toy_scheme():
    package = pathlib.Path(jaxpic.__file__).parent
    assert not [p for p in package.rglob("*.py") if "euler" in p.read_text().lower()]


class Gaussian(sr.AbstractPairLaw):
    """U = ε exp(−(r/r_eq)²) − its value at r_c = sr_cut · r_eq: purely repulsive."""

    def cutoff(self, p):
        return p.sr_cut * p.r_eq

    def inside(self, r, p, rc, inside):
        return sr.well_depth(p) * (jnp.exp(-(r / p.r_eq) ** 2) - jnp.exp(-(rc / p.r_eq) ** 2))


sr.register_law("gauss", Gaussian())


def test_a_new_pair_law_reaches_the_scene_and_the_neighbour_list():
    scene = jaxpic.scenes.rayleigh_taylor(short_range="gauss", r_eq=1.0, sr_amplitude=0.05,
                                          sr_cut=1.5, sr_coupling="direct", nx=8, ny=16,
                                          y_int=8.0, y_size=2.0, rho1=2.0, rho2=6.0, pm_top=6.0,
                                          dtype="float64")
    assert scene.scheme.sr_neighbors.r_cut == pytest.approx(1.5)
    x, p = scene.state.x, scene.params.sr
    listed = pair_accelerations(scene.scheme, scene.params, x, scene.state.neighbors)
    every = sr.brute_force_accelerations("gauss", p, x, neighbors.periodic_x(8.0))
    assert float(jnp.max(jnp.abs(every))) > 0
    np.testing.assert_allclose(np.asarray(listed), np.asarray(every), rtol=0, atol=1e-12)
