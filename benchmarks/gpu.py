"""One short run on whatever accelerator JAX sees: the speed table, a sweep against one run, and
a pair-force run (issue 21, item 5).

Three parts, each timed warm (compile excluded; best of ``REPEATS``) on ``jax.devices()[0]``:

* **speed**: the paper's Rayleigh–Taylor step (``rayleigh_taylor``, adiabatic, CIC, float32) at
  1×, 4× and 16× its ≈31,500 particles (densities and magnetic pressure scaled together, so the
  physics is the same; ``benchmarks/speed.py``'s scaling): steps/s and ns per particle-step of
  a jitted ``trajectory`` of ``STEPS`` steps;
* **sweep**: ``jaxpic.sweep.run_group`` of 32 members (g from 0.04 to 0.06, ``vmap``, sharded
  over every device; on a CPU one per core) against one member on one device, the paper's
  scene, ``STEPS`` steps: 32 single runs' time over the batch's (speed-up > 1: the batch pays);
* **pair force**: the clean pair-force run of ``benchmarks/short_range_speed.py`` (``soft``,
  direct coupling, balanced start, dt 0.1) through ``jaxpic.simulate`` for ``PAIR_STEPS`` steps,
  as a user runs it, once to compile and then timed (a reallocation the first run made is made
  again, from the compile cache): wall time over the whole run, ns per particle-step, and the
  list's rebuilds per step.

Units: seconds, steps/s, ns per particle per step. The device string heads the output, so the
figures say which card they came from. On a CPU the whole script runs with one host device per
core (``sweep.use_every_core``, set before JAX starts, as ``jaxpic sweep`` does), which makes its
single runs about 19 % slower than ``benchmarks/speed.py``'s one-device ones (measured on two
tests of the suite: 45 s against 38 s). Meant to take under 5 minutes on a GPU (not yet run on
one); on CPU use ``--quick``
(1× only, 200 steps, 8 members), about 2 minutes on 2 cores.

Usage: ``python benchmarks/gpu.py [--quick]``; writes ``benchmarks/results/gpu_<platform>.{md,json}``
(``results/quick/`` with ``--quick``).
"""

from __future__ import annotations

import argparse
import json
import os
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
REPEATS = 3


def _best(fn, repeats=REPEATS):
    """Seconds of the fastest of ``repeats`` warm calls of ``fn()`` (one call first, to compile)."""
    import jax

    jax.block_until_ready(fn())
    best = float("inf")
    for _ in range(repeats):
        t0 = time.perf_counter()
        jax.block_until_ready(fn())
        best = min(best, time.perf_counter() - t0)
    return best


def speed(scales, steps):
    import jax

    import jaxpic
    from jaxpic.scenes import rayleigh_taylor

    rows = []
    for s in scales:
        scene = rayleigh_taylor(rho1=3.0 * s, rho2=12.3 * s, pm_top=24.0 * s, dt=0.1)
        run = jax.jit(jaxpic.trajectory(scene.scheme.step, steps, save_every=steps))
        t = _best(lambda scene=scene, run=run: run(scene.state, scene.params)[0].x)
        n = int(scene.state.x.shape[0])
        rows.append(dict(scale=s, n_particles=n, steps=steps, time_s=t, steps_per_s=steps / t,
                         ns_per_particle_step=t / (steps * n) * 1e9))
        print("speed", rows[-1], flush=True)
    return rows


def sweep_against_one(members, steps):
    import jax
    import numpy as np

    from jaxpic import sweep
    from jaxpic.scenes import rayleigh_taylor

    out = {}
    for b in (1, members):
        scenes = sweep.build_scenes(rayleigh_taylor, [{"g": float(g)} for g in np.linspace(0.04, 0.06, b)]
                                    if b > 1 else [{"g": 0.05}], {})
        devices = jax.devices()[:1] if b == 1 else None  # the baseline: one run on one device
        out[b] = _best(lambda scenes=scenes, devices=devices: sweep.run_group(
            scenes, steps, batching="vmap", devices=devices), repeats=2)
    row = dict(members=members, steps=steps, one_s=out[1], batch_s=out[members],
               speed_up=members * out[1] / out[members])
    print("sweep", row, flush=True)
    return row


def pair_run(steps):
    import jaxpic
    from jaxpic.scenes import rayleigh_taylor

    scene = rayleigh_taylor(short_range="soft", sr_coupling="direct", sr_start="balanced", dt=0.1)
    jaxpic.simulate(scene, steps, save_every=10, progress=False)  # compile (and any reallocation)
    t0 = time.perf_counter()
    res = jaxpic.simulate(scene, steps, save_every=10, progress=False)
    t = time.perf_counter() - t0
    n = int(scene.state.x.shape[0])
    row = dict(n_particles=n, steps=steps, time_s=t, ns_per_particle_step=t / (steps * n) * 1e9,
               rebuilds_per_step=int(res.state.neighbors.rebuilds) / steps)
    print("pair", row, flush=True)
    return row


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="1x only, 200 steps, 8 members (CPU)")
    args = ap.parse_args(argv)

    from jaxpic.sweep import use_every_core

    use_every_core()  # before any JAX operation: a CPU sweep then runs a member stream per core
    import jax

    dev = jax.devices()[0]
    device = f"{dev.platform}: {getattr(dev, 'device_kind', '')} ({len(jax.devices())} device(s))"
    print(device, flush=True)
    t0 = time.perf_counter()
    steps = 200 if args.quick else 1000
    res = dict(device=device, quick=args.quick,
               speed=speed((1,) if args.quick else (1, 4, 16), steps),
               sweep=sweep_against_one(8 if args.quick else 32, steps),
               pair=pair_run(200 if args.quick else 900))
    res["wall_s"] = time.perf_counter() - t0
    lines = [f"# jaxpic on {device}", "",
             f"Generated by `python benchmarks/gpu.py{' --quick' if args.quick else ''}` in "
             f"{res['wall_s']:.0f} s (load average {os.getloadavg()[0]:.1f} at the end). float32, "
             "warm times, compile excluded.", "",
             "| particles | steps | s | steps/s | ns/particle-step |", "|---|---|---|---|---|"]
    lines += [f"| {r['n_particles']:,} | {r['steps']} | {r['time_s']:.3f} | {r['steps_per_s']:.0f} | "
              f"{r['ns_per_particle_step']:.1f} |" for r in res["speed"]]
    s, p = res["sweep"], res["pair"]
    lines += ["", f"Sweep: {s['members']} members in {s['batch_s']:.2f} s against one in {s['one_s']:.3f} s "
              f"({s['steps']} steps): {s['speed_up']:.2f}x the throughput of {s['members']} single runs.", "",
              f"Pair force (`soft`, direct, balanced, dt 0.1, {p['n_particles']:,} particles, {p['steps']} "
              f"steps through `simulate`): {p['time_s']:.1f} s, {p['ns_per_particle_step']:.0f} ns/particle-step, "
              f"{p['rebuilds_per_step']:.2f} list rebuilds a step."]
    out = HERE / "results" / ("quick" if args.quick else "")
    out.mkdir(parents=True, exist_ok=True)
    stem = f"gpu_{dev.platform}"
    (out / f"{stem}.md").write_text("\n".join(lines) + "\n")
    (out / f"{stem}.json").write_text(json.dumps(res, indent=1))
    print("\n".join(lines))


if __name__ == "__main__":
    main()
