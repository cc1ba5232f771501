"""Speed of the adiabatic step on the paper's Rayleigh–Taylor scene.

For the default scene (≈31,500 particles) and for 4× and 16× the particles, in float32 and
float64, this measures

* steps per second and nanoseconds per particle per step of a jitted
  ``trajectory(make_step(scheme), n_steps)`` (best of several warm repeats; median beside it);
* compile time: the first call minus a warm call;
* peak memory: JAX device memory stats where the backend has them, else the peak resident set
  size of the process (``resource.getrusage``); plus XLA's own estimate of the step's temporary
  buffers (``compiled.memory_analysis()``);
* the step's cost as a multiple of a *floor*: one CIC deposit of density plus one CIC gather of
  a 2-component field at the same particles (one shared stencil), run in the same kind of
  compiled loop, at the same particles, in the same process.

Each (particles, dtype) case runs in its own subprocess, so compile times are cold, float64
(which switches on ``jax_enable_x64`` process-wide) cannot leak into float32 cases, and each
peak-memory figure belongs to one case only.

More particles with the same physics: densities and the magnetic pressure level scale together,
``rayleigh_taylor(rho1=3 s, rho2=12.3 s, pm_top=24 s)``; every speed (sound, Alfvén, fast) and
growth rate in code units is unchanged and the particle count scales by s.

Run: ``python benchmarks/speed.py`` (≈1–3 minutes on 2 CPU cores), ``--quick`` for a smoke run.
Writes ``benchmarks/results/speed.md`` and the raw numbers ``speed.json`` (``results/quick/``
with ``--quick``).
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import resource
import statistics
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent

# Targets for the default float32 scene (reported as PASS/MISS, never asserted).
TARGET_NS = 100.0
TARGET_FLOOR_RATIO = 4.0
TARGET_COMPILE_S = 15.0

FULL = dict(scales=(1, 4, 16), dtypes=("float32", "float64"), steps={1: 200, 4: 100, 16: 50},
            repeats={1: 5, 4: 4, 16: 3})
QUICK = dict(scales=(1,), dtypes=("float32",), steps={1: 20}, repeats={1: 2})


# ---------------------------------------------------------------------------------------------
# Worker: one case, in its own process
# ---------------------------------------------------------------------------------------------

def _rss_now_mib() -> float:
    """Current resident set size (Linux /proc; falls back to the peak)."""
    try:
        with open("/proc/self/statm") as f:
            pages = int(f.read().split()[1])
        return pages * os.sysconf("SC_PAGE_SIZE") / 2**20
    except OSError:
        return _rss_peak_mib()


def _rss_peak_mib() -> float:
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    return peak / 2**20 if sys.platform == "darwin" else peak / 2**10  # bytes on macOS, KiB on Linux


def _timed(fn, *args):
    import jax

    t0 = time.perf_counter()
    jax.block_until_ready(fn(*args))
    return time.perf_counter() - t0


def _floor_loop(grid, n_steps):
    """``n_steps`` × (CIC stencil, deposit of density, gather of a 2-component field).

    Each iteration depends on the last (the gathered field nudges the positions by a negligible
    amount), so XLA can neither hoist the work out of the loop nor drop it.
    """
    import jax
    import jax.numpy as jnp

    from jaxpic.forces.pressure import PARITY as VECTOR_PARITY
    from jaxpic.interp import Shape, deposit, gather, stencil

    def body(_, x):
        st = stencil(grid, x, Shape.CIC)
        rho = deposit(grid, st)
        f = gather(st, jnp.stack([rho, rho]), VECTOR_PARITY)
        return x + jnp.asarray(1e-9, x.dtype) * f

    return jax.jit(lambda x: jax.lax.fori_loop(0, n_steps, body, x))


def worker(scale: int, dtype: str, n_steps: int, repeats: int) -> dict:
    import jax

    from jaxpic.scenes import rayleigh_taylor
    from jaxpic.schemes import make_step
    from jaxpic.simulate import trajectory

    rss_import = _rss_now_mib()

    scene = rayleigh_taylor(rho1=3.0 * scale, rho2=12.3 * scale, pm_top=24.0 * scale, dtype=dtype)
    n = int(scene.settings["n_particles"])
    assert scene.state.x.dtype == jax.numpy.dtype(dtype), (scene.state.x.dtype, dtype)
    rss_ready = _rss_now_mib()

    run = jax.jit(trajectory(make_step(scene.config), n_steps))
    first = _timed(run, scene.state, scene.params)
    warm = [_timed(run, scene.state, scene.params) for _ in range(repeats)]

    floor = _floor_loop(scene.config.grid, n_steps)
    floor_first = _timed(floor, scene.state.x)
    floor_warm = [_timed(floor, scene.state.x) for _ in range(repeats)]

    device = jax.devices()[0]
    stats = device.memory_stats()
    if stats and "peak_bytes_in_use" in stats:
        mem_kind, mem_mib = "device peak_bytes_in_use", stats["peak_bytes_in_use"] / 2**20
    else:
        mem_kind, mem_mib = "process peak RSS (getrusage)", _rss_peak_mib()
    t0 = time.perf_counter()  # ahead-of-time lower + compile: a second view of compile time
    fresh = jax.jit(trajectory(make_step(scene.config), n_steps))  # a new function: no cache hit
    compiled = fresh.lower(scene.state, scene.params).compile()
    aot_s = time.perf_counter() - t0
    try:  # XLA's estimate of the step loop's scratch buffers
        ma = compiled.memory_analysis()
        xla_temp = ma.temp_size_in_bytes / 2**20
        xla_args = ma.argument_size_in_bytes / 2**20
    except Exception:  # noqa: BLE001 - not every backend reports it
        xla_temp = xla_args = float("nan")

    best, med = min(warm), statistics.median(warm)
    return {
        "scale": scale, "dtype": dtype, "n_particles": n, "n_steps": n_steps, "repeats": repeats,
        "device": f"{device.platform}:{device.device_kind}",
        "step_s_best": best / n_steps, "step_s_median": med / n_steps,
        "compile_s": first - best, "compile_aot_s": aot_s,
        "floor_s_best": min(floor_warm) / n_steps, "floor_compile_s": floor_first - min(floor_warm),
        "mem_kind": mem_kind, "mem_mib": mem_mib,
        "rss_import_mib": rss_import, "rss_ready_mib": rss_ready,
        "xla_temp_mib": xla_temp, "xla_args_mib": xla_args,
    }


# ---------------------------------------------------------------------------------------------
# Driver
# ---------------------------------------------------------------------------------------------

def run_case(scale, dtype, n_steps, repeats) -> dict:
    cmd = [sys.executable, __file__, "--worker", str(scale), dtype, str(n_steps), str(repeats)]
    proc = subprocess.run(cmd, capture_output=True, text=True)
    if proc.returncode != 0:
        raise RuntimeError(f"case s={scale} {dtype} failed:\n{proc.stderr[-4000:]}")
    return json.loads(proc.stdout.strip().splitlines()[-1])


def _mark(ok: bool) -> str:
    return "PASS" if ok else "MISS"


def render(rows: list[dict], wall: float, quick: bool, load=(float("nan"),) * 2) -> tuple[str, str]:
    """(plain-text table, Markdown document)."""
    header = ["particles", "scale", "dtype", "steps/s", "ns/particle/step (best / median)",
              "compile s (first-warm / AOT)", "floor ms/step", "step / floor", "peak mem MiB", "XLA temp MiB"]
    body = []
    for r in rows:
        ns_best = r["step_s_best"] / r["n_particles"] * 1e9
        ns_med = r["step_s_median"] / r["n_particles"] * 1e9
        body.append([
            f"{r['n_particles']:,}", f"{r['scale']}x", r["dtype"], f"{1 / r['step_s_best']:.1f}",
            f"{ns_best:.1f} / {ns_med:.1f}", f"{r['compile_s']:.2f} / {r['compile_aot_s']:.2f}",
            f"{r['floor_s_best'] * 1e3:.3f}", f"{r['step_s_best'] / r['floor_s_best']:.2f}",
            f"{r['mem_mib']:.0f}", f"{r['xla_temp_mib']:.1f}",
        ])

    def fmt(rows_, sep=" | ", edge=("", "")):
        widths = [max(len(str(x[i])) for x in rows_) for i in range(len(rows_[0]))]
        return [edge[0] + sep.join(str(c).ljust(w) for c, w in zip(x, widths)) + edge[1]
                for x in rows_]

    text = fmt([header] + body, sep="  ")
    text.insert(1, "-" * len(text[0]))
    md = fmt([header, ["---"] * len(header)] + body, sep=" | ", edge=("| ", " |"))

    targets = []
    ref = next((r for r in rows if r["scale"] == 1 and r["dtype"] == "float32"), None)
    if ref is not None:
        ns = ref["step_s_best"] / ref["n_particles"] * 1e9
        ratio = ref["step_s_best"] / ref["floor_s_best"]
        targets = [
            f"ns/particle/step = {ns:.1f}  (target <= {TARGET_NS:.0f})  {_mark(ns <= TARGET_NS)}",
            f"step / floor     = {ratio:.2f}  (target <= {TARGET_FLOOR_RATIO:.0f})  "
            f"{_mark(ratio <= TARGET_FLOOR_RATIO)}",
            f"compile          = {ref['compile_s']:.2f} s  (target < {TARGET_COMPILE_S:.0f} s)  "
            f"{_mark(ref['compile_s'] < TARGET_COMPILE_S)}",
        ]
    r0 = rows[0]
    notes = [
        f"device: {r0['device']}; host: {platform.machine()}, {os.cpu_count()} CPU cores, "
        f"Python {platform.python_version()}; total benchmark wall time {wall:.0f} s"
        + (" (--quick)" if quick else ""),
        "steps per timed call: " + ", ".join(f"{r['scale']}x {r['dtype']}: {r['n_steps']}"
                                              for r in rows)
        + "; warm repeats: " + ", ".join(f"{k}x: {n}" for k, n in {r["scale"]: r["repeats"] for r in rows}.items())
        + "; steps/s and step/floor use the best repeat (other processes share these cores: "
        f"load average {load[0]:.1f} at start, {load[1]:.1f} at end).",
        "compile s = first call - best warm call (tracing + XLA compilation; noisy when one "
        "call takes seconds) / AOT = a separate jit(...).lower(...).compile() of the same loop.",
        "floor = one CIC stencil + deposit of density + gather of a 2-component field "
        "(wall parities as the step's), in a fori_loop of the same length, same particles.",
        f"peak mem = {r0['mem_kind']} of the case's own process (it includes Python, JAX and "
        "the scene setup; RSS after importing jax and jaxpic / after building the scene, MiB: "
        + ", ".join(f"{r['scale']}x {r['dtype']}: {r['rss_import_mib']:.0f} / "
                    f"{r['rss_ready_mib']:.0f}" for r in rows) + "). "
        "XLA temp = the compiled loop's scratch buffers (memory_analysis).",
    ]
    out_text = "\n".join(text + [""] + (["Targets, float32 default scene:"]
                                        + ["  " + t for t in targets] + [""] if targets else [])
                         + notes)
    md_doc = "\n".join(
        ["# Speed of the adiabatic step (Rayleigh–Taylor scene)", "",
         "Generated by `python benchmarks/speed.py" + (" --quick" if quick else "") + "`.", ""]
        + md + [""]
        + (["## Targets (float32, default scene)", ""] + [f"- {t}" for t in targets] + [""]
           if targets else [])
        + ["## Notes", ""] + [f"- {n}" for n in notes] + [""])
    return out_text, md_doc


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--quick", action="store_true", help="tiny smoke run (well under 30 s)")
    parser.add_argument("--out", type=Path, default=None, help="Markdown output file")
    parser.add_argument("--worker", nargs=4, metavar=("SCALE", "DTYPE", "STEPS", "REPEATS"),
                        help=argparse.SUPPRESS)
    args = parser.parse_args(argv)

    if args.worker:
        scale, dtype, steps, repeats = args.worker
        print(json.dumps(worker(int(scale), dtype, int(steps), int(repeats))))
        return

    plan = QUICK if args.quick else FULL
    out = args.out or HERE / "results" / ("quick/speed.md" if args.quick else "speed.md")
    t0 = time.perf_counter()
    load0 = os.getloadavg()[0]
    rows = []
    for scale in plan["scales"]:
        for dtype in plan["dtypes"]:
            print(f"  running {scale}x particles, {dtype} ...", flush=True)
            rows.append(run_case(scale, dtype, plan["steps"][scale], plan["repeats"][scale]))
    text, md = render(rows, time.perf_counter() - t0, args.quick, (load0, os.getloadavg()[0]))
    print()
    print(text)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(md)
    out.with_suffix(".json").write_text(json.dumps(rows, indent=1))
    print(f"\nwrote {out} and {out.with_suffix('.json').name}")


if __name__ == "__main__":
    main()
