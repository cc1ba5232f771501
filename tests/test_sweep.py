"""Sweeps: vmapped members equal single runs; bad members are refused first; sharding over two
forced host devices (batch axis, vmapped or mapped, one run's particle axis, and the fit's
members with their derivatives) equals the unsharded run."""

import dataclasses
import json
import os
import subprocess
import sys
import textwrap

import equinox as eqx
import jax.numpy as jnp
import numpy as np
import pytest

import jaxpic
from jaxpic import cli, io, sweep
from jaxpic.scenes import rayleigh_taylor

SMALL = dict(nx=16, ny=16, y_int=8.0, y_size=2.0, rho1=2.0, rho2=6.0, pm_top=6.0, dtype="float64")


@pytest.fixture(scope="module")
def g_mode_sweep():
    """g × mode on the small RT scene, t = 20 (400 steps): one vmapped batch of four."""
    return sweep.sweep(rayleigh_taylor, sweep.grid(g=[0.04, 0.06], mode=[1, 2]), 400, base=SMALL)


def test_grid_is_the_cartesian_product_last_name_fastest():
    assert sweep.grid(g=[1, 2], mode=[3, 4]) == [
        {"g": 1, "mode": 3}, {"g": 1, "mode": 4}, {"g": 2, "mode": 3}, {"g": 2, "mode": 4}]


@pytest.mark.xdist_group("g_mode_sweep")  # its module fixture built once
def test_members_equal_single_runs(g_mode_sweep):
    # vmap changes nothing but the batching: each member's series equals simulate() of its own
    # scene to float64 rounding (sums of ~1000 particles reordered: 1e-12 relative).
    r = g_mode_sweep
    assert r.groups == [[0, 1, 2, 3]] and r.finite.all()  # mode is data: one batch
    ref = jaxpic.simulate(r.scenes[3], 400, save_every=10, progress=False).diagnostics
    for name, series in ref.items():
        np.testing.assert_allclose(r.diagnostics[3][name], series, rtol=1e-12, atol=1e-13,
                                   err_msg=name)


@pytest.mark.xdist_group("g_mode_sweep")  # its module fixture built once
def test_sweep_growth_rates_follow_theory(g_mode_sweep):
    # The small scene (16 x 16, ~1000 particles) measures within 1–5 % of its exact theory
    # (measured: -0.9, -4.0, -0.4, -4.2 %); 8 % leaves room for the fit window's spread.
    rates = g_mode_sweep.growth_rates()
    np.testing.assert_allclose(rates["growth_rate"], rates["growth_rate_theory"], rtol=0.08)
    assert np.all(np.diff(rates["growth_rate_theory"][[0, 2]]) > 0)  # faster at larger g
    assert np.all(rates["growth_rate_spread"] < 0.1 * rates["growth_rate"])


def test_bad_member_is_refused_before_anything_runs(monkeypatch):
    monkeypatch.setattr(sweep, "run_group", lambda *a, **k: pytest.fail("ran before validating"))
    with pytest.raises(ValueError, match=r"member 1 \(nu=1.5\): nu must lie in \[0, 1\]"):
        sweep.sweep(rayleigh_taylor, [{"nu": 0.5}, {"nu": 1.5}], 10, base=SMALL)
    with pytest.raises(ValueError, match="member 0 .*n_steps must be a positive multiple"):
        sweep.sweep(rayleigh_taylor, [{"g": 0.05}], 15, base=SMALL)


def test_static_differences_make_separate_batches():
    # nx changes the grid (static) and the particle count: two batches, in order of appearance.
    members = [{"nx": 16}, {"nx": 8, "mode": 1}, {"nx": 16, "mode": 2}]
    r = sweep.sweep(rayleigh_taylor, members, 200, base=SMALL, measure=False)
    assert r.groups == [[0, 2], [1]]
    assert [d["n_particles"][0] for d in r.diagnostics] == [s.settings["n_particles"] for s in r.scenes]
    assert r.scenes[1].settings["n_particles"] < r.scenes[0].settings["n_particles"]


def test_non_finite_member_is_named_or_kept_apart():
    # A NaN g poisons one member only; throw=False keeps the others, throw=True names it.
    def scene_fn(**kw):
        s = rayleigh_taylor(**{k: v for k, v in kw.items() if k != "poison"})
        if kw.get("poison"):
            s = dataclasses.replace(s, params=eqx.tree_at(lambda p: p.g, s.params, jnp.asarray(jnp.nan, s.params.g.dtype)))
        return s

    members = [{"poison": False}, {"poison": True}]
    r = sweep.sweep(scene_fn, members, 200, base=SMALL, throw=False)
    assert r.finite.tolist() == [True, False] and r.growth[1] is None
    assert np.all(np.isfinite(r.diagnostics[0]["kinetic_energy"]))
    with pytest.raises(jaxpic.NonFiniteError, match=r"member 1 \(poison=True\)"):
        sweep.sweep(scene_fn, members, 200, base=SMALL)


def test_cli_sweep_writes_the_file_contract(tmp_path, capsys):
    out = tmp_path / "sw.h5"
    args = ["sweep", "rayleigh-taylor", "--vary", "g=0.04,0.06", "--vary", "dt=0.05,0.1",
            "--t-end", "20", "--out", str(out)]
    for k, v in SMALL.items():
        args += ["--set", f"{k}={v}"]
    assert cli.main(args) == 0
    f = io.read_sweep(out)
    s = f["sweep"]
    assert f["attrs"]["varied"] == ["g", "dt"]
    np.testing.assert_allclose(s["g"], [0.04, 0.04, 0.06, 0.06])
    np.testing.assert_allclose(s["dt"], [0.05, 0.1, 0.05, 0.1])
    for key in ("growth_rate", "growth_rate_theory", "growth_rate_spread"):
        assert s[key].shape == (4,)
    assert np.all(np.isfinite(s["growth_rate_theory"]))
    # the same end time for every member: 400 steps of 0.05, 200 steps of 0.1
    assert [len(m["diagnostics"]["t"]) for m in f["members"]] == [41, 21, 41, 21]
    assert f["members"][1]["diagnostics"]["t"][-1] == pytest.approx(20.0)
    assert f["members"][2]["params"]["g"] == pytest.approx(0.06)
    assert (tmp_path / "sw.png").stat().st_size > 10_000
    assert "growth rate" in capsys.readouterr().out


def test_cli_sweep_refuses_a_bad_member_and_writes_nothing(tmp_path, capsys):
    out = tmp_path / "sw.h5"
    args = ["sweep", "rayleigh-taylor", "--vary", "nu=0.5,2", "--out", str(out)]
    assert cli.main(args + [f"--set={k}={v}" for k, v in SMALL.items()]) == 2
    assert "member 1 (nu=2.0): nu must lie in [0, 1]" in capsys.readouterr().err
    assert not out.exists() and not list(tmp_path.iterdir())


_TWO_DEVICES = textwrap.dedent("""
    import json, math, jax, jax.numpy as jnp, numpy as np
    jax.config.update("jax_enable_x64", True)
    import jaxpic
    from jaxpic import fit, shard, sweep
    from jaxpic.diagnostics import diagnose
    from jaxpic.scenes import rayleigh_taylor
    small = json.loads({small!r})
    assert len(jax.devices()) == 2, jax.devices()
    out = {{}}
    # batch axis: 5 members on 2 devices (padded to 6)
    members = sweep.grid(g=[0.04, 0.06], mode=[1, 2]) + [dict(g=0.05, mode=3)]
    a = sweep.sweep(rayleigh_taylor, members, 100, base=small, measure=False, batching="vmap")
    b = sweep.sweep(rayleigh_taylor, members, 100, base=small, measure=False,
                    devices=jax.devices()[:1])
    c = sweep.sweep(rayleigh_taylor, members, 100, base=small, measure=False)  # auto: map, a stream a device
    out["batch_devices"] = sweep.batch_sharding().mesh.size
    out["map_rel"] = max(float(np.max(np.abs(dc[k] - db[k])) / max(np.max(np.abs(db[k])), 1.0))
                         for dc, db in zip(c.diagnostics, b.diagnostics) for k in dc if k != "t")
    out["batch_rel"] = max(float(np.max(np.abs(da[k] - db[k])) / max(np.max(np.abs(db[k])), 1.0))
                           for da, db in zip(a.diagnostics, b.diagnostics) for k in da if k != "t")
    # particle axis of one run (grid-only scheme: pressure, Lorentz, gravity, B advanced)
    s = rayleigh_taylor(**small)
    fs, ds = shard.run_sharded(s, 100)
    run = jax.jit(jaxpic.trajectory(jaxpic.make_step(s.config), 100, save_every=10,
                                    post_process=lambda st, p: diagnose(s.config, p, st, s.mode)))
    fu, du = run(s.state, s.params)
    out["particle_devices"] = len(fs.x.sharding.device_set)
    out["particle_x"] = float(np.max(np.abs(fs.x - fu.x)))
    out["particle_v"] = float(np.max(np.abs(fs.v - fu.v)))
    out["particle_b_rel"] = float(np.max(np.abs(fs.b - fu.b)) / np.max(np.abs(fu.b)))
    out["particle_diag_rel"] = max(float(np.max(np.abs(ds[k] - du[k])) / max(np.max(np.abs(du[k])), 1.0))
                                   for k in ds if k != "t")
    # the fit's derivative: 3 members (m = 2, 3 seeds; padded to 4), grid-only scene, 50 steps
    kw = dict(sigma_target=0.5, modes=(2,), seeds=(0.0, 1 / 3, 2 / 3), base=small | {{"dt": 0.1}},
              n_steps=50, window=(1, 5))
    s = rayleigh_taylor(**kw["base"], mode=2)
    data = fit.derivative_inputs(fit.seeded_scenes([s], kw["seeds"]),
                                 fit.target_growth_rates(s, kw["modes"], kw["sigma_target"]))
    u = {{"g": jnp.log(s.params.g)}}

    def derivative(method, devices):
        d = fit._derivative(s.config, small["pm_top"], "paper", 50, 10, (1, 5), ("g",), 1,
                            method, "auto", sweep.batch_sharding(devices).mesh)
        return jax.tree.map(np.asarray, d(u, *data))

    def rel(a, b):
        return float(np.max(np.abs(a - b)) / np.max(np.abs(b)))

    jac1, (r1, gam1) = derivative("gauss-newton", jax.devices()[:1])  # vmap on one device
    jac2, (r2, gam2) = derivative("gauss-newton", jax.devices())  # lax.map a device (auto)
    whole = fit.fit(rayleigh_taylor, ["g"], n_iter=0, **kw)  # every device by default
    out["fit_rel"] = {{"r": rel(r2, r1), "gamma": rel(gam2, gam1), "jacobian": rel(jac2["g"], jac1["g"]),
                      "gamma_fit": rel(whole.gamma_start, gam1.mean(axis=1))}}
    print("RESULT", json.dumps(out))
""")


@pytest.mark.slow
def test_sharded_equals_unsharded_on_two_host_devices():
    # Separate process: the device count is fixed when JAX starts. The batch split changes only
    # the vectorised sums' order (measured 4e-16 relative); the particle split reorders each
    # deposit across devices (measured 2e-14 in x after 100 steps). Both: 1e-12. The fit's
    # derivative on two devices (3 members padded to 4, lax.map a device) against one (vmap):
    # r, γ and the forward-mode Jacobian measured 1e-15 apart; 1e-10 leaves the chaotic runs'
    # rounding room. (The reverse-mode loss gradient, the "sgd" method, was 2e-14 from
    # 2⟨r ∂r/∂log g⟩ by hand; its compile, 25 s, is left out of the suite.)
    env = {**os.environ, "XLA_FLAGS": "--xla_force_host_platform_device_count=2",
           "JAX_PLATFORMS": "cpu"}
    code = _TWO_DEVICES.format(small=json.dumps(SMALL))
    proc = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True,
                          timeout=300)
    assert proc.returncode == 0, proc.stderr[-3000:]
    out = json.loads(proc.stdout.split("RESULT", 1)[1])
    assert out["batch_devices"] == 2 and out["particle_devices"] == 2
    assert out["batch_rel"] < 1e-12 and out["map_rel"] < 1e-12  # lax.map: members one by one
    assert out["particle_x"] < 1e-12 and out["particle_v"] < 1e-12
    assert out["particle_b_rel"] < 1e-12 and out["particle_diag_rel"] < 1e-12
    assert max(out["fit_rel"].values()) < 1e-10, out["fit_rel"]
