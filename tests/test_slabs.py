"""The slab decomposition (``jaxpic.slabs``) against the one-device run, on forced host devices.

Everything runs in one subprocess with four host devices (the device count is fixed when JAX
starts). Every scheme runs on owned grid columns (B split along x, ghost columns exchanged;
the θ-scheme's pressure too, its projection a distributed SOR). The slabs reorder each
deposit's sum across devices and each list's pairs, and the owned columns translate positions
into a device's block and back, so the runs agree to rounding, not bit for bit; 1e-10 relative
is the issue's bar, and what was measured (32 x 16, 200 steps) was 1e-15 to 1e-13 relative;
the θ-scheme with the pair law on four slabs of owned columns (20 x 16, 200 steps) 2e-16 to
1.3e-14, 1.9e-11 its solver residual (max|∇·U| ~ 1e-7, ψ's mean summed in another order); the
energy-conserving scheme on four slabs (16 x 16, 200 steps) at most 7e-15, positions 4e-14
cells, its books (total energy + relaxation dissipation) 3e-16.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap

import pytest

pytestmark = pytest.mark.slow  # one subprocess of 1–2 CPU minutes: start it early

SMALL = dict(nx=16, ny=16, y_int=8.0, y_size=2.0, rho1=2.0, rho2=6.0, pm_top=6.0, dtype="float64")
PAIRS = dict(short_range="soft", sr_cross=0.5)  # two fluids: labels and an unlike-pair excess

_RUNS = textwrap.dedent("""
    import dataclasses, json
    import jax, numpy as np
    from jaxpic.scenes import alfven_wave, rayleigh_taylor, uniform_gas
    from jaxpic.simulate import simulate
    from jaxpic.slabs import Slabs, run_slabs, slab_mesh

    SKIP = ("neighbor_rebuilds",)  # the diagnostics' own list, rebuilt on its own schedule

    def compare(ref, res):
        # largest error of each diagnostic relative to its series' largest value; momentum
        # relative to the momentum scale sqrt(2 N E_k) (its mean is ~0, round-off sets it)
        d, out = ref.diagnostics, {{}}
        p_scale = np.sqrt(2 * d["n_particles"][0] * np.max(d["kinetic_energy"]))
        for k, a in d.items():
            if k in SKIP:
                continue
            scale = p_scale if k.startswith("momentum") else np.max(np.abs(a))
            out[k] = float(np.max(np.abs(res.diagnostics[k] - a)) / max(scale, 1e-300))
        out["x"] = float(np.max(np.abs(np.asarray(res.state.x) - np.asarray(ref.state.x))))
        return out

    def grown(res):
        return [(s, dataclasses.asdict(a), dataclasses.asdict(b)) for s, a, b in res.reallocations]

    def tiny(scene, n, **small):  # the first buffer sizes with some cut far down
        return dataclasses.replace(Slabs(scene.config, n).capacity(scene.state), **small)

    out, devices = {{}}, jax.devices()
    scene = rayleigh_taylor(**{small})
    ref = simulate(scene, 200, save_every=20, chunk=100, progress=False)  # the CLI's chunks

    # no pair force, through the CLI's files: 100 steps on two slabs, then a restart to step 200
    # on two slabs again and one on one device
    from jaxpic import cli, io
    sets = [a for k, v in {small}.items() for a in ("--set", f"{{k}}={{v}}")]
    common = ["--save-every", "20", "--snapshot-every", "100", "--no-progress", "--no-figure"]
    assert cli.main(["run", "rayleigh-taylor", "--steps", "100", "--devices", "2", "--out", "half.h5"]
                    + common + sets) == 0
    for name, more in (("plain_2", ["--devices", "2"]), ("restart_one", [])):
        assert cli.main(["run", "rayleigh-taylor", "--restart", "half.h5", "--steps", "200",
                         "--out", name + ".h5"] + more + common) == 0
        run = io.read_run(name + ".h5")
        d, x = run["diagnostics"], run["snapshots"][-1]["state"]["x"]
        out[name] = compare(ref, type(ref)(diagnostics=d, snapshots=[], state=dataclasses.replace(ref.state, x=x)))
        out[name + "_lengths"] = sorted({{len(v) for v in d.values()}})
        out[name + "_counters"] = [sorted(set(d["slab_particles"].tolist())), sorted(set(d["slab_id_mismatch"].tolist()))]

    # with the pair force, on four slabs, the halo buffers a third of what they need: they
    # overflow, are grown and the chunk rerun
    scene = rayleigh_taylor(**{small}, **{pairs})
    ref = simulate(scene, 200, save_every=20, chunk=200, progress=False)
    cut = tiny(scene, 4, halo=Slabs(scene.config, 4).capacity(scene.state).halo // 3)
    res = run_slabs(scene, 200, save_every=20, devices=devices, capacity=cut)
    out["pairs_4"], out["pairs_4_grown"] = compare(ref, res), grown(res)
    carry = Slabs(scene.config, 4).pack(scene.state, cut, slab_mesh(devices))
    out["b_shards"] = sorted({{tuple(s.data.shape) for s in carry["b"].addressable_shards}})
    out["rebuilds"] = [int(res.diagnostics["slab_rebuilds"][-1]), int(ref.diagnostics["neighbor_rebuilds"][-1])]

    # the θ-scheme (SOR) with the same pair law on four slabs of owned columns, 20/4 = 5 each
    # (its G: the projection's density smoothing reads two columns more), its projection a
    # distributed SOR
    scene = rayleigh_taylor(**dict({small}, nx=20), **{pairs}, scheme="incompressible", solver="sor")
    ref = simulate(scene, 200, save_every=20, chunk=200, progress=False)
    res = run_slabs(scene, 200, save_every=20, devices=devices)
    out["theta_pairs_4"] = compare(ref, res)
    out["theta_pressure"] = float(np.max(np.abs(np.asarray(res.state.pressure) - np.asarray(ref.state.pressure)))
                                  / np.max(np.abs(np.asarray(ref.state.pressure))))
    out["theta_iterations"] = bool(np.array_equal(res.diagnostics["solver_iterations"],
                                                  ref.diagnostics["solver_iterations"]))
    carry = Slabs(scene.config, 4).pack(scene.state, Slabs(scene.config, 4).capacity(scene.state),
                                        slab_mesh(devices))
    out["theta_shards"] = sorted({{tuple(s.data.shape) for s in carry["pressure"].addressable_shards}})
    # its RT has no B: the θ-scheme's Alfvén wave (B_x, B_y) packed on two slabs (not run)
    wave = alfven_wave(nx=16, ny=8, scheme="incompressible", solver="sor", dtype="float64")
    carry = Slabs(wave.config, 2).pack(wave.state, Slabs(wave.config, 2).capacity(wave.state),
                                       slab_mesh(devices[:2]))
    out["theta_b_shards"] = sorted({{tuple(s.data.shape) for s in carry["b"].addressable_shards}})

    # the energy-conserving scheme (TSC, ν 0.5 of order 3) on four slabs of owned columns: each
    # device's part of E over its own nodes, its forces by jax.grad through the ghost exchanges
    scene = rayleigh_taylor(**{small}, forces="energy")
    ref = simulate(scene, 200, save_every=20, chunk=200, progress=False)
    res = run_slabs(scene, 200, save_every=20, devices=devices)
    out["energy_4"] = compare(ref, res)
    books = lambda r: (r.diagnostics["total_energy"]  # noqa: E731
                       + r.diagnostics["relaxation_dissipation"])
    out["energy_books"] = float(np.max(np.abs(books(res) - books(ref))) / np.max(np.abs(books(ref))))

    # a noisy gas (Poisson load, random velocities) across four slabs for 500 steps, the
    # migration buffers 2 a side
    gas = uniform_gas(nx=16, ny=8, ppc_side=2, load="random", dtype="float64")
    v = np.random.default_rng(1).normal(0.0, 0.5, gas.state.v.shape)
    gas = dataclasses.replace(gas, state=dataclasses.replace(gas.state, v=jax.numpy.asarray(v)))
    ref = simulate(gas, 500, save_every=50, chunk=500, progress=False)
    res = run_slabs(gas, 500, save_every=50, chunk=500, devices=devices, capacity=tiny(gas, 4, migration=2))
    slab = lambda x: np.floor(np.asarray(x)[:, 0] / 4.0)
    out["gas"], out["gas_grown"] = compare(ref, res), grown(res)
    out["gas_ids"] = dict(n=int(gas.state.x.shape[0]),
                          count=res.diagnostics["slab_particles"].tolist(),
                          mismatch=res.diagnostics["slab_id_mismatch"].tolist(),
                          moved=float(np.mean(slab(res.state.x) != slab(gas.state.x))))
    print("RESULT" + json.dumps(out))
""")


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    env = {**os.environ, "XLA_FLAGS": "--xla_force_host_platform_device_count=4",
           "JAX_PLATFORMS": "cpu"}
    code = _RUNS.format(small=SMALL, pairs=PAIRS)
    proc = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True,
                          timeout=600, cwd=tmp_path_factory.mktemp("slabs"))
    assert proc.returncode == 0, proc.stderr[-3000:]
    return json.loads(proc.stdout.split("RESULT", 1)[1])


def _within(errors: dict, x_tol: float = 1e-10):
    assert errors["x"] < x_tol, errors  # cells, at the end
    assert max(v for k, v in errors.items() if k != "x") < 1e-10, errors


def test_slabs_equal_one_device(runs):
    _within(runs["plain_2"])  # no pair force, two slabs (with a restart at step 100)
    _within(runs["pairs_4"])  # two-fluid pair law, four slabs
    assert runs["b_shards"] == [[1, 4, 17]], runs["b_shards"]  # B_z: each device its 16/4 columns
    # the θ-scheme with the law: its solver residual (max|∇·U| ~ 1e-7) reads 2e-11 relative
    # of rounding (ψ's mean summed in another order), within the same 1e-10; the distributed
    # SOR sweeps as often as one device's
    _within(runs["theta_pairs_4"])
    assert runs["theta_pressure"] < 1e-10, runs["theta_pressure"]
    assert runs["theta_iterations"]
    # each device its 20/4 columns of the cell-centre pressure (the warm start); its RT has no
    # B: the Alfvén wave's B_x, B_y, 16/2 columns a device (its runs on slabs checked by hand)
    assert runs["theta_shards"] == [[5, 16]], runs["theta_shards"]
    assert runs["theta_b_shards"] == [[2, 8, 9]], runs["theta_b_shards"]
    # the energy scheme: its books (total energy + relaxation dissipation) as well
    _within(runs["energy_4"])
    assert runs["energy_books"] < 1e-10, runs["energy_books"]


def test_slabs_refuse_what_they_cannot_run():
    from jaxpic.scenes import rayleigh_taylor
    from jaxpic.slabs import Slabs

    with pytest.raises(ValueError, match="solver='sor'"):
        Slabs(rayleigh_taylor(**SMALL, scheme="incompressible").config, 2)  # CG, the default
    with pytest.raises(ValueError, match="multiple"):  # owned columns: 16 not in 3 slabs
        Slabs(rayleigh_taylor(**SMALL, forces="energy", shape="tsc", nu=0.5, nu_order=3).config, 3)
    with pytest.raises(ValueError, match="5 ghost columns"):  # the θ-scheme's G: 4 columns too few
        Slabs(rayleigh_taylor(**SMALL, scheme="incompressible", solver="sor").config, 4)


def test_a_slab_run_restarts_on_one_device_and_on_slabs(runs):
    # the CLI's file of a 100-step two-slab run, continued to step 200 with --devices 2
    # ("plain_2" above) and without: every series as long as t, the slab counters going on at
    # N and 0 on one device; the one-device continuation equal to the one-device run as well
    _within(runs["restart_one"])
    for name in ("plain_2", "restart_one"):
        assert runs[name + "_lengths"] == [11], (name, runs[name + "_lengths"])
        count, mismatch = runs[name + "_counters"]
        assert len(count) == 1 and mismatch == [0], (name, runs[name + "_counters"])


def test_list_is_rebuilt_only_when_needed(runs):
    # rebuilds over the 200 steps (slabs, one device): fewer than half the steps, where a list
    # rebuilt every step (slots that churn) would take 200
    slabs, _ = runs["rebuilds"]
    assert 1 <= slabs < 100, runs["rebuilds"]


def test_overflow_is_reallocated_and_rerun(runs):
    halo = runs["pairs_4_grown"]  # (step, old, new) of each reallocation
    assert halo and halo[-1][2]["halo"] > halo[0][1]["halo"], halo
    migration = runs["gas_grown"]
    assert migration and migration[-1][2]["migration"] > 2, migration
    # the noisy gas's rounding grows faster: 1e-11 cells after 500 steps measured, 1e-9 allowed
    _within(runs["gas"], x_tol=1e-9)


def test_migration_keeps_every_particle(runs):
    gas = runs["gas_ids"]
    assert set(gas["count"]) == {gas["n"]}  # the live slots, every 50 steps
    assert set(gas["mismatch"]) == {0}  # the sorted ids are 0 … N − 1: none lost, none twice
    assert gas["moved"] > 0.2, gas  # and migration happened: a fifth changed slab, 75 % measured
