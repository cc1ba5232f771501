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

``--sizes`` measures the same per case from 64² to 512² cells at the scene's density (31k to 2M
particles), strong scaling per size and a weak series (``WEAK`` columns of 512 rows a device),
20 steps a chunk, each case in its own process. That process's host RSS (peak after the scene's
build, and at its end) and the scene's build time are reported too; a case whose XLA estimate
over its devices, or whose RSS, would pass 0.7 of the memory available (at most 14 GiB) is
stopped and its row says why.

Usage: ``python benchmarks/scaling.py [--quick | --sizes]``; writes
``benchmarks/results/scaling.{md,json}`` (``scaling_quick.{md,json}`` with ``--quick``: the
32 × 32 cases, 40 steps; ``scaling_sizes.{md,json}`` with ``--sizes``, rewritten after each case).
"""

from __future__ import annotations

import json
import os
import pathlib
import resource
import subprocess
import sys
import threading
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
SIZES = "--sizes" in sys.argv
STEPS = 40 if QUICK else 20 if SIZES else 100
GRIDS = (64, 128, 256, 512)  # --sizes: square grids at the scene's density, ≈ 7.65 particles a cell
WEAK = 128  # --sizes: columns a device of the weak series, on 512 rows (≈ 500k particles a device)
CASE_TIMEOUT_S = 1200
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


def case(scene, n: int, max_bytes: int | None = None) -> dict:
    """One slab run of ``scene`` on ``n`` devices (see the module doc); ``max_bytes``: refuse
    to run a chunk whose XLA memory estimate, summed over the devices, passes it (MemoryError)."""
    slabs = Slabs(scene.config, n)
    mesh = slab_mesh(jax.devices()[:n])
    state, params = scene.state, scene.params
    n_particles = int(state.x.shape[0])
    cap = slabs.capacity(state)
    nbrs = neighbors.allocate(slabs.spec, state.x) if slabs.pairs else None
    carry = slabs.pack(state, cap, mesh)
    run = slabs.chunk(mesh, cap, STEPS, 1, n_particles, scene.mode, carry)
    t0 = time.perf_counter()
    lowered = run.lower(carry, params, nbrs)
    lower_s = time.perf_counter() - t0
    compiled = lowered.compile()
    compile_s = time.perf_counter() - t0
    mem, parts = None, None
    try:
        m = compiled.memory_analysis()
        parts = dict(arguments=int(m.argument_size_in_bytes), outputs=int(m.output_size_in_bytes),
                     temporaries=int(m.temp_size_in_bytes))
        mem = sum(parts.values())
    except Exception:  # not every backend reports one
        pass
    if max_bytes is not None and mem is not None and n * mem > max_bytes:
        raise MemoryError(f"XLA's estimate {mem / 2**30:.1f} GiB/device × {n} devices is past the "
                          f"{max_bytes / 2**30:.1f} GiB allowed")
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
    return dict(devices=n, particles=n_particles, grid=f"{scene.config.grid.nx}x{scene.config.grid.ny}",
                ns_per_particle_step=wall / (n_particles * STEPS) * 1e9, compile_s=compile_s, lower_s=lower_s,
                halo_migration_bytes_per_step=sent["ppermute"], rebuild_bytes=sent["rebuild_ppermute"],
                grid_allreduce_bytes_per_step=sent["psum"], grid_ghost_bytes_per_step=sent["grid_ppermute"],
                ghost_columns=slabs.ghosts,
                memory_bytes=mem, memory_parts=parts, rebuilds_per_step=float(out["slab_rebuilds"][-1]) / STEPS if slabs.pairs else None,
                capacity=dict(particles=cap.particles, halo=cap.halo,
                                                migration=cap.migration, pairs=cap.pairs))


def baseline(scene) -> float:
    """ns/particle-step of the one-device ``simulate`` (a second, compiled run)."""
    simulate(scene, STEPS, save_every=STEPS, chunk=STEPS, progress=False)
    t0 = time.perf_counter()
    simulate(scene, STEPS, save_every=STEPS, chunk=STEPS, progress=False)
    return (time.perf_counter() - t0) / (int(scene.state.x.shape[0]) * STEPS) * 1e9


def peak_rss_mib() -> float:
    """This process's peak resident memory so far, MiB (Linux reports KiB)."""
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


def rss_guard(limit_mib: float):
    """Exit this (child) process, code 3, once its resident memory passes ``limit_mib``: a case
    too large for the machine ends alone, before the kernel's OOM killer picks some process."""
    page = os.sysconf("SC_PAGE_SIZE") / 2**20

    def watch():
        while True:
            with open("/proc/self/statm") as f:
                if int(f.read().split()[1]) * page > limit_mib:
                    print(f"ERROR host RSS past {limit_mib:.0f} MiB", flush=True)
                    os._exit(3)
            time.sleep(0.2)

    threading.Thread(target=watch, daemon=True).start()


def memory_limit_mib() -> float:
    """What one case may hold: 0.7 of the memory available now, at most 14 GiB."""
    with open("/proc/meminfo") as f:
        avail = next(int(line.split()[1]) for line in f if line.startswith("MemAvailable")) / 1024
    return min(14 * 1024, 0.7 * avail)


def sizes_child(pairs: bool, nx: int, ny: int, n: int):
    """One ``--sizes`` case in this process (n = 0: the one-device ``simulate``); prints its
    row as ``ROW {json}``."""
    limit = memory_limit_mib()
    rss_guard(limit)
    t0 = time.perf_counter()
    scene = rayleigh_taylor(nx=nx, ny=ny, y_int=ny / 2, **(PAIRS if pairs else {}))
    build = dict(build_s=time.perf_counter() - t0, rss_build_mib=peak_rss_mib())
    if n == 0:
        r = dict(devices=0, particles=int(scene.state.x.shape[0]), grid=f"{nx}x{ny}",
                 simulate_ns=baseline(scene))
    else:
        r = case(scene, n, max_bytes=int(limit * 2**20))
    print("ROW " + json.dumps(r | build | dict(rss_peak_mib=peak_rss_mib(), pairs=pairs)), flush=True)


def sizes_main():
    """``--sizes``: every case in its own process (its host RSS its own; one too large fails
    alone and is reported), strong over ``GRIDS`` and weak over ``WEAK`` columns a device."""
    load0 = os.getloadavg()
    plan = [(p, g, g, n, "strong") for p in (False, True) for g in GRIDS for n in (1, 2, 4, 0)]
    plan += [(p, WEAK * n, GRIDS[-1], n, "weak") for p in (False, True) for n in (1, 2)]
    rows = []
    for pairs, nx, ny, n, kind in plan:
        t0 = time.perf_counter()
        cmd = [sys.executable, __file__, "--sizes", "--one", str(int(pairs)), str(nx), str(ny), str(n)]
        try:
            done = subprocess.run(cmd, capture_output=True, text=True, timeout=CASE_TIMEOUT_S)
            out = [line for line in done.stdout.splitlines() if line.startswith(("ROW ", "ERROR "))]
            if out and out[-1].startswith("ROW "):
                r = json.loads(out[-1][4:])
            else:
                why = out[-1][6:] if out else (done.stderr.strip().splitlines() or [""])[-1]
                r = dict(error=f"exit {done.returncode}: {why}"[:300])
        except subprocess.TimeoutExpired:
            r = dict(error=f"past {CASE_TIMEOUT_S} s")
        r |= dict(pairs=pairs, kind=kind, grid=f"{nx}x{ny}", devices=n, case_s=time.perf_counter() - t0)
        rows.append(r)
        print(json.dumps(r), flush=True)
        write_sizes(rows, load0)
    write_sizes(rows, load0, final=True)


def write_sizes(rows, load0, final: bool = False):
    """``scaling_sizes.{json,md}`` of the rows so far: the strong cases' rows carry their
    one-device ``simulate``; the weak series on 4 devices is the strong 512² case."""
    load1 = os.getloadavg()
    OUT.mkdir(exist_ok=True)
    (OUT / "scaling_sizes.json").write_text(json.dumps(dict(rows=rows, steps=STEPS, load_before=load0,
                                                           load_after=load1, complete=final), indent=1))
    sim = {(r["pairs"], r["grid"]): r.get("simulate_ns") for r in rows if r["devices"] == 0}
    table = [r for r in rows if r["devices"] > 0]
    table += [r | dict(kind="weak") for r in rows
              if r["kind"] == "strong" and r["devices"] == 4 and r["grid"] == f"{GRIDS[-1]}x{GRIDS[-1]}"]
    table.sort(key=lambda r: (r["pairs"], r["kind"] == "weak"))  # stable: sizes, devices in order

    def num(x, f="{:.0f}"):
        return "–" if x is None else f.format(x)

    lines = ["# Slabs over host devices, 64² to 512² (31k to 2M particles)", "",
             f"`benchmarks/scaling.py --sizes`, {STEPS} steps a chunk (timed on its second call), float32, "
             f"4 host devices on {len(os.sched_getaffinity(0))} of {os.cpu_count()} cores; load average "
             f"{load0[0]:.1f} before, {load1[0]:.1f} after{'' if final else ' (incomplete: a run in progress)'}. "
             f"Each case in its own process: build is the scene's (`rayleigh_taylor`), RSS that process's "
             f"peak (after the build; at its end). Weak: {WEAK} columns × {GRIDS[-1]} rows a device.", "",
             "| pair force | scaling | grid | particles | devices | ns/particle-step | one-device simulate | "
             "build s | lower + compile s | halo B/step/device (migration without a pair force) | "
             "a rebuild adds B | rebuilds/step | grid ghosts B/step/device (G) | grid all-reduce B/step/device | "
             "XLA MiB/device (arguments + outputs + temporaries) | host RSS MiB (build; end) | note |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in table:
        head = f"| {'soft' if r['pairs'] else 'none'} | {r['kind']} | {r['grid']} | "
        base = num(sim.get((r["pairs"], r["grid"]))) if r["kind"] == "strong" else "–"
        if "error" in r:
            lines.append(head + f"{r.get('particles', '–')} | {r['devices']} | – | {base} | "
                         + "– | " * 9 + f"not run: {r['error']} |")
            continue
        mem = num(r["memory_bytes"] and r["memory_bytes"] / 2**20, "{:.1f}")
        if r.get("memory_parts"):
            mem += " ({:.1f} + {:.1f} + {:.1f})".format(*(v / 2**20 for v in r["memory_parts"].values()))
        lines.append(head + f"{r['particles']} | {r['devices']} | {r['ns_per_particle_step']:.0f} | {base} | "
                     f"{r['build_s']:.1f} | {r['lower_s']:.1f} + {r['compile_s'] - r['lower_s']:.1f} | "
                     f"{r['halo_migration_bytes_per_step']} | {r['rebuild_bytes']} | "
                     f"{num(r['rebuilds_per_step'], '{:.2f}')} | {r['grid_ghost_bytes_per_step']} "
                     f"({r['ghost_columns']}) | {r['grid_allreduce_bytes_per_step']} | {mem} | "
                     f"{r['rss_build_mib']:.0f}; {r['rss_peak_mib']:.0f} | |")
    errors = [r for r in rows if r["devices"] == 0 and "error" in r]
    lines += [""] + [f"One-device simulate, {'soft' if r['pairs'] else 'none'} {r['grid']}: not run: "
                     f"{r['error']}" for r in errors]
    (OUT / "scaling_sizes.md").write_text("\n".join(lines) + "\n")


def main():
    if SIZES:
        if "--one" in sys.argv:
            pairs, nx, ny, n = (int(a) for a in sys.argv[sys.argv.index("--one") + 1:][:4])
            return sizes_child(bool(pairs), nx, ny, n)
        return sizes_main()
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
