"""Cost of the short-range force: ns per particle-step of the RT scene with and without it.

For each size (``--scales 1 2 4``: the paper's 64 x 64 and 2x, 4x per side at the same
densities, i.e. 1x, 4x and 16x the particles), law (``--laws``: ``paper``, eq. 26 at the paper's
settings; ``soft``, the clean run with the repulsive law) and neighbour-list format, runs
``--steps`` steps (``--dt``, the paper's 0.05) of the float32 scene with and without the force
through ``jaxpic.simulate`` (so rebuilds, overflow reruns and diagnostics are all counted, warm:
the compile is excluded and reported beside), and reports ns/particle-step averaged over the
whole run, the list rebuilds per step, the list's capacity and the XLA temporary memory of the
compiled step. Also times one forced rebuild and one force evaluation alone.

Usage: ``python benchmarks/short_range_speed.py [--scales 1] [--laws soft paper]
[--formats dense sparse ordered] [--steps 110] [--dt 0.05]``; writes
``benchmarks/results/short_range_speed.{json,md}``. Run it on quiet cores: the table records the
load average.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import pathlib
import time

import jax
import numpy as np

import jaxpic
from jaxpic import neighbors as nb
from jaxpic.scenes import rayleigh_taylor
from jaxpic.schemes.adiabatic import pair_accelerations

OUT = pathlib.Path(__file__).parent / "results"


def timed(fn, *args, repeats=3):
    jax.block_until_ready(fn(*args))
    best = np.inf
    for _ in range(repeats):
        t = time.perf_counter()
        jax.block_until_ready(fn(*args))
        best = min(best, time.perf_counter() - t)
    return best


def compile_time(scene, steps):
    """Seconds to compile what ``simulate`` runs, its scanned chunk of ``steps`` steps (call it
    before running: JAX caches the executable, and a second compile takes no time)."""
    from jaxpic.simulate import _compiled_blocks

    carry = (scene.state, jax.numpy.asarray(-1, jax.numpy.int32), jax.numpy.asarray(0, jax.numpy.int32))
    lowered = _compiled_blocks(scene.config, scene.mode, 10).lower(carry, scene.params, steps // 10)
    t0 = time.perf_counter()
    lowered.compile()
    return time.perf_counter() - t0


LAWS = {  # the paper's eq. 26 at its own settings, and the clean run of short_range_clean.py
    "paper": dict(short_range="paper"),
    "soft": dict(short_range="soft", sr_coupling="direct", sr_start="balanced"),
}


def case(scale, fmt, steps, law, dt):
    """One run of ``steps`` steps: compiled once, then timed warm (reruns after an overflow and
    the rebuilds included); ``law`` None is the run without the force."""
    force = law is not None
    size = dict(nx=64 * scale, ny=64 * scale, y_int=32.0 * scale, y_size=4.0 * scale)
    kw = dict(LAWS[law], sr_format=fmt) if force else {}
    scene = rayleigh_taylor(**size, dt=dt, **kw)
    n = scene.state.x.shape[0]
    compile_s = compile_time(scene, steps)  # first: once compiled, the executable is cached
    go = lambda: jaxpic.simulate(scene, steps, save_every=10, chunk=steps, progress=False)  # noqa: E731
    t0 = time.perf_counter()
    go()  # compiles (and reallocates, compiling again, if the list overflows)
    first = time.perf_counter() - t0
    t0 = time.perf_counter()
    res = go()
    wall = time.perf_counter() - t0
    row = {"scale": scale, "law": law or "—", "format": fmt if force else "—", "force": force,
           "particles": n, "dt": dt, "ns_per_particle_step": wall / (n * steps) * 1e9,
           "first_run_s": first, "warm_run_s": wall, "compile_s": compile_s,
           "steps": steps}
    if force:
        d = res.diagnostics
        row.update(rebuilds_per_step=float(d["neighbor_rebuilds"][-1]) / steps,
                   capacity=res.state.neighbors.capacity, reallocations=len(res.reallocations))
        cfg, p, s = scene.config, scene.params, res.state
        spec = cfg.sr_neighbors
        moved = s.x.at[0, 0].add(spec.skin)  # one particle past skin/2: a forced rebuild
        row["rebuild_ms"] = 1e3 * timed(jax.jit(lambda nbrs, x: nb.update(spec, nbrs, x)), s.neighbors, moved)
        row["force_ms"] = 1e3 * timed(jax.jit(lambda x, nbrs: pair_accelerations(cfg, p, x, nbrs)), s.x, s.neighbors)
        step = jax.jit(jaxpic.make_step(cfg))
        mem = step.lower(dataclasses.replace(s, neighbors=s.neighbors), p).compile().memory_analysis()
        row["xla_temp_mib"] = getattr(mem, "temp_size_in_bytes", 0) / 2**20
    print(row, flush=True)
    return row


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--scales", type=int, nargs="+", default=[1])
    ap.add_argument("--formats", nargs="+", default=["dense", "sparse", "ordered"])
    ap.add_argument("--steps", type=int, default=110)
    ap.add_argument("--laws", nargs="+", default=["soft", "paper"], choices=list(LAWS))
    ap.add_argument("--dt", type=float, default=0.05, help="the paper's 0.05")
    ap.add_argument("--append", action="store_true", help="add the rows to the saved table")
    args = ap.parse_args()
    OUT.mkdir(exist_ok=True)
    saved = OUT / "short_range_speed.json"
    rows = json.loads(saved.read_text())["rows"] if args.append and saved.exists() else []
    commands = (json.loads(saved.read_text())["commands"] if args.append and saved.exists() else [])
    commands.append(f"python benchmarks/short_range_speed.py --scales {' '.join(map(str, args.scales))} "
                    f"--steps {args.steps} --dt {args.dt:g} --laws {' '.join(args.laws)} "
                    f"--formats {' '.join(args.formats)}{' --append' if args.append else ''} "
                    f"(load average {os.getloadavg()[0]:.1f} at its end)")
    for scale in args.scales:
        if not any(r["scale"] == scale and not r["force"] for r in rows):  # the baseline, once
            rows.append(case(scale, "dense", args.steps, None, args.dt))
        for law in args.laws:
            for fmt in args.formats:
                rows.append(case(scale, fmt, args.steps, law, args.dt))
    commands[-1] = commands[-1].rsplit(" (load", 1)[0] + f" (load average {os.getloadavg()[0]:.1f} at its end)"
    saved.write_text(json.dumps({"rows": rows, "commands": commands}, indent=1))
    lines = ["# Cost of the short-range force (RT scene, float32)", "",
             "Generated by " + "; then ".join(f"`{c.split(' (load')[0]}` ({c.split(' (', 1)[1]}" for c in commands)
             + f" on {os.cpu_count()} CPU cores. `paper`: eq. 26, "
             "grid coupling, the paper's start; `soft`: the repulsive law, direct coupling, balanced start "
             "(the clean run of `short_range_clean.py`). Whole warm runs through `simulate` (rebuilds, "
             "overflow reruns and diagnostics every 10 steps included; compile excluded).", "",
             "| particles | law | format | ns/particle-step | rebuilds/step | rebuild ms | force ms | capacity | reallocations | compile s | XLA temp MiB |",
             "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    for r in rows:
        g = lambda k, f="{:.2f}": f.format(r[k]) if k in r else "—"  # noqa: E731
        lines.append(f"| {r['particles']} | {r['law']} | {r['format']} | {r['ns_per_particle_step']:.0f} | {g('rebuilds_per_step')} | "
                     f"{g('rebuild_ms', '{:.0f}')} | {g('force_ms', '{:.0f}')} | {g('capacity', '{}')} | "
                     f"{g('reallocations', '{}')} | {r['compile_s']:.1f} | {g('xla_temp_mib', '{:.0f}')} |")
    (OUT / "short_range_speed.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
