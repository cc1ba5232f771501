"""Cost of a run in slabs (``jaxpic.slabs``) over 1, 2 and 4 host devices: strong and weak scaling.

One process with four host devices (``XLA_FLAGS=--xla_force_host_platform_device_count=4``);
each case runs the Rayleigh–Taylor scene (float32, the clean pair law ``soft``, direct
coupling, or no pair force) on the first n of them. Per case:

* ns/particle-step: the wall time of one compiled chunk of ``STEPS`` steps (its second call,
  compilation excluded), over N × STEPS;
* compile time of that chunk (``lower`` + ``compile``);
* bytes sent per device per step, read off the step's jaxpr: every ``ppermute`` operand (the
  buffers have fixed capacity, so these bytes move whether full or not) outside the rebuild's
  ``cond`` (the halo's positions, every step; without a pair force the migration, every
  step), those a rebuild adds (migration and the new halo), the grid's: the owned columns'
  ghost strips (``ppermute`` operands ``[…, G, ny + 1]``: B's ghosts and each deposit's strips
  and refresh) and every ``psum`` operand (a replicated grid's deposits, each an all-reduce of
  ``[nx, ny + 1]``: the θ-scheme's, and every scheme's before grid columns were owned);
* rebuilds per step of the devices' lists over the chunk (pair force only);
* XLA's memory estimate for the chunk (arguments + outputs + temporaries of the compiled
  per-device SPMD program), where the backend reports one;
* the one-device ``simulate`` of the same scene, the baseline.

On a CPU the host devices share the machine's cores: n devices on 2 cores cannot run n times
faster, so the strong-scaling column says what the decomposition costs, not what n GPUs would
give. The load average is printed with the table (other jobs share this machine).

Usage: ``python benchmarks/scaling.py [--quick]``; writes ``benchmarks/results/scaling.{md,json}``
(``scaling_quick.{md,json}`` with ``--quick``: the 32 × 32 cases, 40 steps).
"""

from __future__ import annotations

import json
import os
import pathlib
import sys
import time

os.environ.setdefault("XLA_FLAGS", "--xla_force_host_platform_device_count=4")
os.environ.setdefault("JAX_PLATFORMS", "cpu")

import jax  # noqa: E402
import numpy as np  # noqa: E402

from jaxpic import neighbors  # noqa: E402
from jaxpic.scenes import rayleigh_taylor  # noqa: E402
from jaxpic.simulate import simulate  # noqa: E402
from jaxpic.slabs import Slabs, slab_mesh  # noqa: E402

OUT = pathlib.Path(__file__).parent / "results"
QUICK = "--quick" in sys.argv
STEPS = 40 if QUICK else 100
PAIRS = dict(short_range="soft", sr_coupling="direct", sr_start="balanced")


def comm_bytes(jaxpr, ny: int) -> dict:
    """Bytes of every ``ppermute`` and ``psum`` operand in ``jaxpr`` and its sub-jaxprs: those
    of every step, and those a step with a list rebuild (a ``cond`` branch) adds; a
    ``ppermute`` of grid columns (last axis ``ny + 1``; particle buffers are ``[n]`` or
    ``[n, 2]``) under ``grid_ppermute``."""
    total = {"ppermute": 0, "psum": 0, "rebuild_ppermute": 0, "grid_ppermute": 0}

    def walk(jp, in_cond):
        for eqn in jp.eqns:
            name = eqn.primitive.name
            if name in ("ppermute", "psum"):
                shape = eqn.invars[0].aval.shape
                grid = name == "ppermute" and len(shape) >= 2 and shape[-1] == ny + 1
                key = ("grid_ppermute" if grid else
                       "rebuild_ppermute" if in_cond and name == "ppermute" else name)
                total[key] += sum(int(np.prod(v.aval.shape)) * v.aval.dtype.itemsize for v in eqn.invars)
            for p in eqn.params.values():
                for sub in (p if isinstance(p, (list, tuple)) else [p]):
                    inner = getattr(sub, "jaxpr", sub)
                    if hasattr(inner, "eqns"):
                        walk(inner, in_cond or name == "cond")

    walk(jaxpr.jaxpr, False)
    return total


def case(scene, n: int) -> dict:
    slabs = Slabs(scene.config, n)
    mesh = slab_mesh(jax.devices()[:n])
    state, params = scene.state, scene.params
    n_particles = int(state.x.shape[0])
    cap = slabs.capacity(state)
    nbrs = neighbors.allocate(slabs.spec, state.x) if slabs.pairs else None
    carry = slabs.pack(state, cap, mesh)
    run = slabs.chunk(mesh, cap, STEPS, 1, n_particles, scene.mode, carry)
    t0 = time.perf_counter()
    compiled = run.lower(carry, params, nbrs).compile()
    compile_s = time.perf_counter() - t0
    flags, _, out = compiled(carry, params, nbrs)
    if int(flags):
        raise RuntimeError(f"buffers overflowed (flags {int(flags)}) at {cap}")
    t0 = time.perf_counter()
    jax.block_until_ready(compiled(carry, params, nbrs))
    wall = time.perf_counter() - t0
    one_step = jax.make_jaxpr(lambda c, p: jax.shard_map(
        lambda c, p: slabs.step(c, p, cap), mesh=mesh, in_specs=(slabs.specs(carry), jax.sharding.PartitionSpec()),
        out_specs=slabs.specs(carry), check_vma=False)(c, p))(carry, params)
    sent = comm_bytes(one_step, scene.config.grid.ny)
    mem = None
    try:
        m = compiled.memory_analysis()
        mem = int(m.argument_size_in_bytes + m.output_size_in_bytes + m.temp_size_in_bytes)
    except Exception:  # not every backend reports one
        pass
    return dict(devices=n, particles=n_particles, grid=f"{scene.config.grid.nx}x{scene.config.grid.ny}",
                ns_per_particle_step=wall / (n_particles * STEPS) * 1e9, compile_s=compile_s,
                halo_migration_bytes_per_step=sent["ppermute"], rebuild_bytes=sent["rebuild_ppermute"],
                grid_allreduce_bytes_per_step=sent["psum"], grid_ghost_bytes_per_step=sent["grid_ppermute"],
                ghost_columns=slabs.ghosts,
                memory_bytes=mem, rebuilds_per_step=float(out["slab_rebuilds"][-1]) / STEPS if slabs.pairs else None,
                capacity=dict(particles=cap.particles, halo=cap.halo,
                                                migration=cap.migration, pairs=cap.pairs))


def baseline(scene) -> float:
    """ns/particle-step of the one-device ``simulate`` (a second, compiled run)."""
    simulate(scene, STEPS, save_every=STEPS, chunk=STEPS, progress=False)
    t0 = time.perf_counter()
    simulate(scene, STEPS, save_every=STEPS, chunk=STEPS, progress=False)
    return (time.perf_counter() - t0) / (int(scene.state.x.shape[0]) * STEPS) * 1e9


def main():
    load0 = os.getloadavg()
    sizes = [(32, 32)] if QUICK else [(32, 32), (64, 64)]
    rows = []
    for pairs in (False, True):
        for nx, ny in sizes:  # strong scaling: one scene, more devices
            scene = rayleigh_taylor(nx=nx, ny=ny, y_int=ny / 2, **(PAIRS if pairs else {}))
            base = baseline(scene)
            for n in (1, 2, 4):
                r = case(scene, n) | dict(pairs=pairs, kind="strong", simulate_ns=base)
                rows.append(r)
                print(json.dumps(r), flush=True)
        if not QUICK:  # weak scaling: nx grows with the devices, 32 columns of cells each
            for n in (1, 2, 4):
                scene = rayleigh_taylor(nx=32 * n, ny=32, y_int=16.0, **(PAIRS if pairs else {}))
                r = case(scene, n) | dict(pairs=pairs, kind="weak", simulate_ns=None)
                rows.append(r)
                print(json.dumps(r), flush=True)
    load1 = os.getloadavg()
    OUT.mkdir(exist_ok=True)
    name = "scaling_quick" if QUICK else "scaling"
    (OUT / f"{name}.json").write_text(json.dumps(dict(rows=rows, steps=STEPS, load_before=load0,
                                                      load_after=load1), indent=1))
    lines = ["# Slabs over host devices: strong and weak scaling", "",
             f"`benchmarks/scaling.py{' --quick' if QUICK else ''}`, {STEPS} steps a chunk, float32, "
             f"4 host devices on {len(os.sched_getaffinity(0))} of {os.cpu_count()} cores; load average "
             f"{load0[0]:.1f} before, {load1[0]:.1f} after (other jobs on the same cores: timings good "
             "to a factor ~2).", "",
             "| pair force | scaling | grid | particles | devices | ns/particle-step | one-device simulate | "
             "compile s | sent B/step/device (halo; migration without a pair force) | a rebuild adds (migration, halo) B | rebuilds/step | "
             "grid all-reduce B/step/device | grid ghost columns B/step/device (G) | XLA memory MiB/device |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        mem = "–" if r["memory_bytes"] is None else f"{r['memory_bytes'] / 2**20:.1f}"
        sim = "–" if r["simulate_ns"] is None else f"{r['simulate_ns']:.0f}"
        per = "–" if r["rebuilds_per_step"] is None else f"{r['rebuilds_per_step']:.2f}"
        lines.append(f"| {'soft' if r['pairs'] else 'none'} | {r['kind']} | {r['grid']} | {r['particles']} | "
                     f"{r['devices']} | {r['ns_per_particle_step']:.0f} | {sim} | {r['compile_s']:.1f} | "
                     f"{r['halo_migration_bytes_per_step']} | {r['rebuild_bytes']} | {per} | "
                     f"{r['grid_allreduce_bytes_per_step']} | {r['grid_ghost_bytes_per_step']} "
                     f"({r['ghost_columns']}) | {mem} |")
    (OUT / f"{name}.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
