"""What one derivative evaluation of a fit costs on 1 host device against one per core.

The fit scene of the docs (``docs/sweeps-and-fits.md``: 16 × 16, ρ 2 → 6, pm_top = 6, float64,
300 steps of dt = 0.1, rates over t = 20-29) at modes 1, 2, 3 × 2 loading seeds (6 members), two laws: ``soft``
(the two-fluid pair force, χ = ``sr_cross`` fitted; a neighbour list) and ``none`` (grid only, g
fitted as a stand-in). For each, the Gauss–Newton derivative (``jaxpic.fit._derivative``: the
forward-mode Jacobian of the residuals, what each fit iteration runs) on 1 device and on 2 host
devices (``jaxpic.sweep.use_every_core``, what ``jaxpic fit`` does; the members sharded with
``jax.shard_map``), with the members of each device side by side (``vmap``) or one after another
(``map``). Compiled once, then timed twice: wall and process CPU time of one call, with the load
average (``os.getloadavg``, as ``uptime`` prints it) before each call. Each device count runs in
its own subprocess (fixed when JAX starts).

Run: ``python benchmarks/fit_devices.py`` (about 10 minutes on 2 cores), ``--quick`` (50 steps)
for a smoke run. Writes ``benchmarks/results/fit_devices.md`` and ``.json``.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
SCENE = dict(nx=16, ny=16, y_int=8.0, y_size=2.0, rho1=2.0, rho2=6.0, pm_top=6.0, dtype="float64", dt=0.1)
LAWS = {"soft": (dict(short_range="soft", sr_start="balanced", r_eq=1.5, sr_amplitude=0.05, sr_cross=0.6),
                 "sr_cross"),
        "none": ({}, "g")}
MODES, SEEDS, SIGMA = (1, 2, 3), (0.0, 0.5), 0.2
# steps and saved-sample window: t = 20-29, past the soft law's stalled start (t ≈ 0-20), before
# saturation; --quick: the first 50 steps, whose rates mean nothing (cost only)
RUNS = {False: (300, (20, 29)), True: (50, (1, 4))}


def worker(devices: int, quick: bool) -> list[dict]:
    """The rows of one device count (run in a fresh process)."""
    from jaxpic import sweep

    sweep.use_every_core(devices)
    import jax
    import jax.numpy as jnp

    from jaxpic import fit
    from jaxpic.scenes import rayleigh_taylor

    jax.config.update("jax_enable_x64", True)
    assert len(jax.devices()) == devices, jax.devices()
    mesh = sweep.batch_sharding().mesh
    n_steps, window = RUNS[quick]
    rows = []
    for law, (knobs, name) in LAWS.items():
        scenes = sweep.build_scenes(rayleigh_taylor, [{"mode": m} for m in MODES], SCENE | knobs)
        members = fit.seeded_scenes(scenes, SEEDS)
        data = fit.derivative_inputs(members, fit.target_growth_rates(scenes[0], MODES, SIGMA))
        u = {name: jnp.log(fit._where(scenes[0].params, name)(scenes[0].params))}
        for batching in ("vmap", "map"):
            derivative = fit._derivative(scenes[0].config, SCENE["pm_top"], knobs.get("sr_start", "paper"),
                                         n_steps, 10, window, (name,), len(MODES), "gauss-newton",
                                         batching, mesh)
            t0 = time.perf_counter()
            jax.block_until_ready(derivative(u, *data))
            compile_s = time.perf_counter() - t0
            for repeat in range(2):
                load = os.getloadavg()[0]
                t0, c0 = time.perf_counter(), time.process_time()
                jac, (r, gam) = jax.block_until_ready(derivative(u, *data))
                wall, cpu = time.perf_counter() - t0, time.process_time() - c0
                rows.append({"law": law, "fitted": name, "n_particles": int(scenes[0].state.x.shape[0]),
                             "members": len(members), "n_steps": n_steps, "devices": devices,
                             "window": window, "batching": batching, "repeat": repeat, "first_call_s": compile_s,
                             "wall_s": wall, "cpu_s": cpu, "load": load, "r": [float(x) for x in r],
                             "jacobian": [float(x) for x in jac[name]]})
                print(json.dumps(rows[-1]), file=sys.stderr, flush=True)
    return rows


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--worker", type=int, help=argparse.SUPPRESS)
    args = ap.parse_args()
    n_steps = RUNS[args.quick][0]
    if args.worker:
        print("ROWS", json.dumps(worker(args.worker, args.quick)))
        return
    rows = []
    for devices in (1, 2):
        cmd = [sys.executable, __file__, "--worker", str(devices)] + (["--quick"] if args.quick else [])
        proc = subprocess.run(cmd, capture_output=True, text=True)
        if proc.returncode:
            sys.exit(proc.stderr[-3000:])
        rows += json.loads(proc.stdout.split("ROWS", 1)[1])
    ref = {(r["law"], r["repeat"]): r for r in rows if r["devices"] == 1 and r["batching"] == "vmap"}
    lines = ["# A fit's derivative on 1 device and on 2 host devices", "",
             "Generated by `python benchmarks/fit_devices.py`" + (" --quick" if args.quick else "") + ".", "",
             f"CPU, {os.cpu_count()} cores shared with other jobs; float64; the Gauss–Newton derivative "
             f"(forward-mode Jacobian, one param) of {len(MODES)} modes × {len(SEEDS)} seeds, {n_steps} steps "
             "each. Each configuration timed twice after its first (compiling) call; load is the "
             "1-minute load average just before the call (2 cores: above 2, other jobs shared them). "
             "Δ: the largest difference of r_m (and of ∂r_m/∂log param) from the 1-device vmap "
             "row's, over the largest |r_m| (|∂r_m|).", "",
             "| law | particles | devices | batching | first call s | wall s | CPU s | load | Δr, Δ∂r vs 1 device, vmap |",
             "| --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    for r in rows:
        base = ref[(r["law"], r["repeat"])]
        delta = max(max(abs(a - b) for a, b in zip(r[key], base[key], strict=True))
                    / max(abs(b) for b in base[key]) for key in ("r", "jacobian"))
        lines.append(f"| {r['law']} ({r['fitted']}) | {r['n_particles']:,} | {r['devices']} | {r['batching']} | "
                     f"{r['first_call_s']:.1f} | {r['wall_s']:.2f} | {r['cpu_s']:.2f} | {r['load']:.1f} | "
                     f"{delta:.1e} |")
    out = HERE / "results" / ("quick" if args.quick else "")
    out.mkdir(parents=True, exist_ok=True)
    (out / "fit_devices.md").write_text("\n".join(lines) + "\n")
    (out / "fit_devices.json").write_text(json.dumps(rows, indent=1))
    print("\n".join(lines))


if __name__ == "__main__":
    main()
