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

``--phases`` times instead the clean run (``soft``, direct, balanced) on the paper's 31k-particle
scene at dt 0.1 over its whole length (t = 0–100, past saturation) and in three windows, at the
start (t = 0–10), in the linear phase (t = 40–60) and past saturation (t = 80–100), for each
neighbour list (``--lists``: ``sorted``, the sorted-cell builder, and ``jax_md``, jax-md's
``neighbor_list``, both OrderedSparse; ``dense``, jax-md's Dense list; ``sorted_skin0.45`` and
the like, another skin), interleaved in one process: the windows start from the same states
(those of the ``sorted`` whole run), each run warm (compile excluded), with its rebuilds per
step, the cost of one forced rebuild and of one force evaluation at the window's end. Writes
``benchmarks/results/short_range_phases.{json,md}``.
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
        row.update(list=scene.config.sr_neighbors.strategy,
                   rebuilds_per_step=float(d["neighbor_rebuilds"][-1]) / steps,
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


PHASES = ((0.0, 10.0), (40.0, 60.0), (80.0, 100.0))


def _rebuilds(diagnostics):
    """Rebuilds over a run from its ``neighbor_rebuilds`` series (the counter restarts at 0 when
    a list is reallocated: a fall counts what the new list counted)."""
    r = np.asarray(diagnostics["neighbor_rebuilds"], np.float64)
    step = np.diff(r)
    return float(np.sum(np.where(step >= 0, step, r[1:])))


def _scene_for(list_name, dt):
    """The clean RT scene at ``dt`` with the neighbour list ``list_name`` (``sorted``,
    ``jax_md``, ``dense``, optionally ``_skinS``)."""
    import dataclasses as dc

    name, _, skin = list_name.partition("_skin")
    kw = dict(LAWS["soft"], dt=dt)
    if skin:
        kw["sr_skin"] = float(skin)
    if name == "dense":
        kw["sr_format"] = "dense"
    scene = rayleigh_taylor(**kw)
    if name == "jax_md":
        spec = dc.replace(scene.config.sr_neighbors, builder="jax_md")
        config = dc.replace(scene.config, sr_neighbors=spec)
        scene = dc.replace(scene, scheme=config,
                           state=dc.replace(scene.state, neighbors=nb.allocate(spec, scene.state.x)))
    return scene


def _at(scene, state):
    """``scene`` started from ``state`` (another list's run) with its own list allocated there."""
    import dataclasses as dc

    nbrs = nb.allocate(scene.config.sr_neighbors, state.x)
    return dc.replace(scene, state=dc.replace(state, neighbors=nbrs))


def _run_row(scene, steps, list_name, t0, *, warm=True):
    """One timed run of ``steps`` from ``scene.state`` (a warm-up run first where ``warm``)."""
    go = lambda: jaxpic.simulate(scene, steps, save_every=10, chunk=100, progress=False)  # noqa: E731
    if warm:
        go()
    start, cpu = time.perf_counter(), time.process_time()
    res = go()
    wall, cpu = time.perf_counter() - start, time.process_time() - cpu
    n = scene.state.x.shape[0]
    d = res.diagnostics
    rebuilds = _rebuilds(d)
    row = {"list": list_name, "t0": t0, "t1": t0 + steps * float(scene.params.dt), "steps": steps,
           "particles": n, "ns_per_particle_step": wall / (n * steps) * 1e9, "wall_s": wall,
           "cpu_ns_per_particle_step": cpu / (n * steps) * 1e9, "rebuilds_per_step": rebuilds / steps, "capacity": res.state.neighbors.capacity,
           "reallocations": len(res.reallocations), "load": os.getloadavg()[0]}
    cfg, p, s = scene.config, scene.params, res.state
    spec = cfg.sr_neighbors
    moved = s.x.at[0, 0].add(spec.skin)  # one particle a whole skin on: a forced rebuild
    row["rebuild_ms"] = 1e3 * timed(jax.jit(lambda nbrs, x: nb.update(spec, nbrs, x)), s.neighbors, moved)
    row["rebuild_us_per_particle"] = row["rebuild_ms"] * 1e3 / n
    row["force_ms"] = 1e3 * timed(jax.jit(lambda x, nbrs: pair_accelerations(cfg, p, x, nbrs)), s.x, s.neighbors)
    print(row, flush=True)
    return row, res


def phases(lists, dt, whole_steps, whole_lists=None):
    """Rows of ``--phases``: the whole run per list of ``whole_lists`` (default: all), then each
    window per list, interleaved."""
    scenes = {name: _scene_for(name, dt) for name in lists}
    rows, starts = [], {}
    whole = whole_lists or lists
    marks = sorted({int(round(a / dt)) for a, _ in PHASES} | set(range(100, whole_steps + 1, 100)))
    runs = {}
    for name in whole:  # compiled first (100 steps), so that no chunk below compiles
        jaxpic.simulate(scenes[name], 100, save_every=10, chunk=100, progress=False)
        runs[name] = dict(res=None, wall=0.0, cpu=0.0, states={0: scenes[name].state})
    done = 0
    for m in marks[1:]:  # the whole runs interleaved chunk by chunk: each sees the same load
        for name in whole:
            r = runs[name]
            w0, c0 = time.perf_counter(), time.process_time()
            r["res"] = jaxpic.simulate(scenes[name], m - done, save_every=10, chunk=100,
                                       progress=False, start=r["res"])
            r["wall"] += time.perf_counter() - w0
            r["cpu"] += time.process_time() - c0
            r["states"][m] = r["res"].state
        done = m
    for name in whole:
        r = runs[name]
        res, n = r["res"], scenes[name].state.x.shape[0]
        row = {"list": name, "t0": 0.0, "t1": whole_steps * dt, "steps": whole_steps, "particles": n,
               "ns_per_particle_step": r["wall"] / (n * whole_steps) * 1e9, "wall_s": r["wall"],
               "cpu_ns_per_particle_step": r["cpu"] / (n * whole_steps) * 1e9,
               "rebuilds_per_step": _rebuilds(res.diagnostics) / whole_steps,
               "capacity": res.state.neighbors.capacity, "reallocations": len(res.reallocations),
               "load": os.getloadavg()[0], "whole": True}
        print(row, flush=True)
        rows.append(row)
    starts = runs[whole[0]]["states"]
    for a, b in PHASES:
        for name in lists:
            k = int(round(a / dt))
            row, _ = _run_row(_at(scenes[name], starts[k]), int(round((b - a) / dt)), name, a)
            rows.append(row)
    return rows


def write_phases(rows, command):
    """``short_range_phases.{json,md}``, and the rows as the ``phases`` of
    ``short_range_speed.{json,md}`` (beside its 110-step table)."""
    OUT.mkdir(exist_ok=True)
    (OUT / "short_range_phases.json").write_text(json.dumps({"rows": rows, "command": command}, indent=1))
    lines = _phase_lines(rows, command)
    (OUT / "short_range_phases.md").write_text("\n".join(lines) + "\n")
    saved = OUT / "short_range_speed.json"
    if saved.exists():
        data = json.loads(saved.read_text())
        data["phases"] = {"rows": rows, "command": command}
        saved.write_text(json.dumps(data, indent=1))
        write_table()


def _phase_lines(rows, command):
    lines = ["# The pair force over a whole RT run (clean law, 31k particles, float32, dt 0.1)", "",
             f"Generated by `{command.split(' (load')[0]}` ({command.split(' (', 1)[1].rstrip(')')}, "
             f"on {os.cpu_count()} CPU cores shared with other sessions). `sorted`: the sorted-cell builder "
             "(`jaxpic.sorted_neighbors`, rebuilt when d1 + d2 > skin); `jax_md`: jax-md's "
             "`neighbor_list` (OrderedSparse, rebuilt when a particle moved skin/2); `dense`: "
             "jax-md's Dense list; `_skinS`: another skin (default 0.3). Whole warm runs through "
             "`simulate` (chunks of 100 steps, diagnostics every 10, rebuilds and reruns included; "
             "compile excluded); the whole runs interleaved chunk by chunk, so that each sees the "
             "same load. CPU ns: the process's CPU time (both cores' threads), a measure the other "
             "sessions' load moves less than wall time. The windows start from the same states, those of the first "
             "list's whole run. Rebuild and force: one forced rebuild and one force evaluation at "
             "the window's end (best of 3).", "",
             "| t | list | ns/particle-step | CPU ns/particle-step | rebuilds/step | rebuild ms | "
             "rebuild µs/particle | force ms | capacity | reallocations | load |",
             "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    for r in rows:
        g = lambda k, f="{:.2f}": f.format(r[k]) if k in r else "—"  # noqa: E731
        lines.append(f"| {r['t0']:g}–{r['t1']:g} | {r['list']} | {r['ns_per_particle_step']:.0f} | "
                     f"{g('cpu_ns_per_particle_step', '{:.0f}')} | {g('rebuilds_per_step')} | {g('rebuild_ms', '{:.1f}')} | "
                     f"{g('rebuild_us_per_particle')} | {g('force_ms', '{:.1f}')} | {r['capacity']} | "
                     f"{r['reallocations']} | {r['load']:.1f} |")
    return lines


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--phases", action="store_true", help="the clean run's whole length and windows")
    ap.add_argument("--lists", nargs="+", default=["sorted", "jax_md"])
    ap.add_argument("--whole-steps", type=int, default=1000)
    ap.add_argument("--whole-lists", nargs="+", default=None, help="lists run whole (default: all)")
    ap.add_argument("--scales", type=int, nargs="+", default=[1])
    ap.add_argument("--formats", nargs="+", default=["dense", "sparse", "ordered"])
    ap.add_argument("--steps", type=int, default=110)
    ap.add_argument("--laws", nargs="+", default=["soft", "paper"], choices=list(LAWS))
    ap.add_argument("--dt", type=float, default=None, help="the paper's 0.05 (0.1 with --phases)")
    ap.add_argument("--append", action="store_true", help="add the rows to the saved table")
    args = ap.parse_args()
    if args.dt is None:
        args.dt = 0.1 if args.phases else 0.05
    if args.phases:
        command = (f"python benchmarks/short_range_speed.py --phases --dt {args.dt:g} "
                   f"--whole-steps {args.whole_steps} --lists {' '.join(args.lists)}"
                   + (f" --whole-lists {' '.join(args.whole_lists)}" if args.whole_lists else ""))
        rows = phases(args.lists, args.dt, args.whole_steps, args.whole_lists)
        write_phases(rows, command + f" (load average {os.getloadavg()[0]:.1f} at its end)")
        return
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
    saved_phases = json.loads(saved.read_text()).get("phases") if saved.exists() else None
    saved.write_text(json.dumps({"rows": rows, "commands": commands, "phases": saved_phases}, indent=1))
    write_table()


def write_table():
    """``short_range_speed.md`` from ``short_range_speed.json``: the 110-step table, and the
    ``--phases`` table where one was run."""
    data = json.loads((OUT / "short_range_speed.json").read_text())
    rows, commands = data["rows"], data["commands"]
    lines = ["# Cost of the short-range force (RT scene, float32)", "",
             "Generated by " + "; then ".join(f"`{c.split(' (load')[0]}` ({c.split(' (', 1)[1]}" for c in commands)
             + f" on {os.cpu_count()} CPU cores. `paper`: eq. 26, "
             "grid coupling, the paper's start; `soft`: the repulsive law, direct coupling, balanced start "
             "(the clean run of `short_range_clean.py`). Whole warm runs through `simulate` (rebuilds, "
             "overflow reruns and diagnostics every 10 steps included; compile excluded). list: the "
             "builder (`sorted` or `jax_md`); rows with none predate the sorted-cell list, and "
             "their lists are jax-md's.", "",
             "| particles | law | format | list | ns/particle-step | rebuilds/step | rebuild ms | force ms | capacity | reallocations | compile s | XLA temp MiB |",
             "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    for r in rows:
        g = lambda k, f="{:.2f}": f.format(r[k]) if k in r else "—"  # noqa: E731
        lines.append(f"| {r['particles']} | {r['law']} | {r['format']} | {g('list', '{}')} | {r['ns_per_particle_step']:.0f} | {g('rebuilds_per_step')} | "
                     f"{g('rebuild_ms', '{:.0f}')} | {g('force_ms', '{:.0f}')} | {g('capacity', '{}')} | "
                     f"{g('reallocations', '{}')} | {r['compile_s']:.1f} | {g('xla_temp_mib', '{:.0f}')} |")
    if data.get("phases"):
        lines += ["", *_phase_lines(data["phases"]["rows"], data["phases"]["command"])]
    (OUT / "short_range_speed.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
