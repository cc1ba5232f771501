"""The limits ``jaxpic.stability`` enforces before a run starts, measured (``docs/limits.md``).

Every point is the paper's Rayleigh–Taylor scene (64², its defaults) with one knob moved, built
with ``force=True`` (past the refusal it measures) and run with ``jaxpic.simulate`` to t = 100,
the command line's default end (diagnostics every 0.5 time units, or as near as dt allows):

* **courant**: scheme × shape × dt. Outcome: finite, or the step, time and quantity at which it
  went non-finite; the Courant number is the scene's own (c_max differs with the shape's
  deposit: 7.46 NGP, 6.47 CIC, 6.24 TSC). The energy scheme (its adapted defaults: TSC, ν = 0.5
  of order 3) never went non-finite, so its points also report the m = 1 rate against theory.
  A few points also run to t = 200 (``LONG``).
* **interface**: y_int (and y_size) near the bottom and the top wall, CIC, dt = 0.1: the m = 1
  rate (``measure_growth`` of the mode amplitude) against the scene's theory, or why none fits.
* **mode**: m on 64 cells, CIC and TSC, dt = 0.1: the rate against theory.
* **waves**: the sound and magnetosonic waves (uniform background) at C = 1.7 and 1.95, every
  shape, to t = 70: finite or not (the leapfrog limit 2 is kept there).

Run: ``python benchmarks/limits.py`` (≈25 minutes on 2 shared CPU cores), ``--quick`` for a
smoke run (a point of each, short). Writes ``benchmarks/results/limits.md`` and the raw rows
``limits.json`` (``results/quick/`` with ``--quick``).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import time
import warnings
from pathlib import Path

HERE = Path(__file__).resolve().parent

COURANT = {("brunel", "ngp"): (0.05, 0.07, 0.08, 0.085, 0.1, 0.2),
           ("brunel", "cic"): (0.2, 0.23, 0.25, 0.26, 0.28, 0.3),
           ("brunel", "tsc"): (0.2, 0.25, 0.27, 0.3),
           ("energy", "tsc"): (0.2, 0.22, 0.235, 0.25, 0.3, 0.6)}
LONG = {("brunel", "ngp"): (0.05, 0.07), ("brunel", "cic"): (0.2, 0.23), ("brunel", "tsc"): (0.2, 0.25)}
INTERFACE = ((2, 4), (3, 4), (4, 4), (5, 4), (6, 4), (8, 4), (12, 4), (3, 2), (4, 2), (3, 1), (4, 1),
             (10, 8), (12, 8), (59, 4), (58, 4), (56, 4))
MODES = {"cic": (4, 6, 8, 11, 16, 21, 30), "tsc": (8, 11, 13, 16, 21)}
WAVE_COURANT = (1.7, 1.95)

QUICK = dict(courant={("brunel", "cic"): (0.3,)}, long={}, interface=((3, 4),), modes={"cic": (30,)},
             wave_courant=(1.95,), t_end=20.0)


def run_point(scene, t_end: float, fit: bool) -> dict:
    """``scene`` to ``t_end``: finite or where it went non-finite, and (``fit``) the seeded
    mode's rate against the scene's theory."""
    from jaxpic.diagnostics import measure_growth
    from jaxpic.simulate import NonFiniteError, simulate

    dt = float(scene.params.dt)
    every = max(1, round(0.5 / dt))
    n = every * math.ceil(round(t_end / dt, 6) / every)
    t0 = time.perf_counter()
    try:
        d = simulate(scene, n, save_every=every, progress=False).diagnostics
    except NonFiniteError as err:
        return dict(finite=False, step=err.step, t=err.t, quantities=err.quantities,
                    wall_s=time.perf_counter() - t0)
    row = dict(finite=True, wall_s=time.perf_counter() - t0)
    if fit:
        theory = scene.theory["growth_rate"]
        try:
            f = measure_growth(d["t"], d["mode_amplitude"], d["kinetic_energy"])
        except ValueError as err:
            row.update(rate=None, theory=theory, why=str(err))
        else:
            row.update(rate=f["growth_rate"], theory=theory, error=f["growth_rate"] / theory - 1,
                       spread=f["growth_rate_spread"], window=list(f["t_window"]))
    return row


def _rt(**kw):
    from jaxpic.scenes import rayleigh_taylor

    with warnings.catch_warnings():  # every point here is past or near a limit, on purpose
        warnings.simplefilter("ignore")
        return rayleigh_taylor(force=True, **kw)


def measure(plan: dict) -> dict:
    from jaxpic.scenes import magnetosonic_wave, sound_wave

    t_end = plan["t_end"]
    out = {"courant": [], "interface": [], "mode": [], "waves": []}
    for (forces, shape), dts in plan["courant"].items():
        for dt in dts:
            scene = _rt(forces=forces, shape=shape, dt=dt)
            for horizon in (t_end, 2 * t_end) if dt in plan["long"].get((forces, shape), ()) else (t_end,):
                row = dict(forces=forces, shape=shape, dt=dt, t_end=horizon,
                           courant=scene.settings["courant_number"],
                           **run_point(scene, horizon, fit=forces == "energy"))
                out["courant"].append(row)
                print("courant", row, flush=True)
    for y_int, y_size in plan["interface"]:
        row = dict(y_int=y_int, y_size=y_size, wall=min(y_int, 64 - y_int),
                   **run_point(_rt(y_int=float(y_int), y_size=float(y_size), dt=0.1), t_end, fit=True))
        out["interface"].append(row)
        print("interface", row, flush=True)
    for shape, modes in plan["modes"].items():
        for m in modes:
            row = dict(shape=shape, mode=m, wavelength=64 / m,
                       **run_point(_rt(shape=shape, mode=m, dt=0.1), t_end, fit=True))
            out["mode"].append(row)
            print("mode", row, flush=True)
    for name, fn, c_max in (("sound", sound_wave, 1.0), ("magnetosonic", magnetosonic_wave, math.sqrt(2.0))):
        for shape in ("ngp", "cic", "tsc"):
            for c in plan["wave_courant"]:
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore")
                    scene = fn(shape=shape, dt=c / c_max, force=True)
                row = dict(wave=name, shape=shape, courant=c, **run_point(scene, 0.7 * t_end, fit=False))
                out["waves"].append(row)
                print("waves", row, flush=True)
    return out


def _outcome(r: dict) -> str:
    if not r["finite"]:
        return f"non-finite at t = {r['t']:.4g} ({', '.join(r['quantities'])})"
    if "theory" not in r:
        return "finite"
    if r["rate"] is None:
        return f"finite; no exponential phase (theory {r['theory']:.4f})"
    return (f"finite; rate {r['rate']:.4f} vs theory {r['theory']:.4f}: {r['error']:+.1%} "
            f"(window t = {r['window'][0]:.0f}–{r['window'][1]:.0f})")


def table(out: dict, t_end: float, header: str) -> str:
    lines = ["# Limits enforced before a run starts", "", header, "",
             f"## Courant number (RT 64², to t = {t_end:g}; LONG points also to {2 * t_end:g})", "",
             "| forces | shape | dt | C = c_max dt | to t | outcome |", "|---|---|---|---|---|---|"]
    lines += [f"| {r['forces']} | {r['shape']} | {r['dt']:g} | {r['courant']:.2f} | {r['t_end']:g} | "
              f"{_outcome(r)} |" for r in out["courant"]]
    lines += ["", "## Interface and walls (RT 64², CIC, dt = 0.1, m = 1)", "",
              "| y_int | y_size | distance to the wall | outcome |", "|---|---|---|---|"]
    lines += [f"| {r['y_int']:g} | {r['y_size']:g} | {r['wall']:g} ({'bottom' if r['y_int'] < 32 else 'top'}) | "
              f"{_outcome(r)} |" for r in out["interface"]]
    lines += ["", "## Mode and grid (RT 64², dt = 0.1)", "",
              "| shape | m | wavelength, cells | outcome |", "|---|---|---|---|"]
    lines += [f"| {r['shape']} | {r['mode']} | {r['wavelength']:.3g} | {_outcome(r)} |" for r in out["mode"]]
    lines += ["", f"## Uniform waves (to t = {0.7 * t_end:g})", "", "| wave | shape | C | outcome |",
              "|---|---|---|---|"]
    lines += [f"| {r['wave']} | {r['shape']} | {r['courant']:g} | {_outcome(r)} |" for r in out["waves"]]
    return "\n".join(lines) + "\n"


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="a point of each, short (smoke run)")
    args = parser.parse_args(argv)
    plan = (QUICK if args.quick else
            dict(courant=COURANT, long=LONG, interface=INTERFACE, modes=MODES,
                 wave_courant=WAVE_COURANT, t_end=100.0))
    results = HERE / "results" / ("quick" if args.quick else "")
    results.mkdir(parents=True, exist_ok=True)
    t0, load0 = time.perf_counter(), os.getloadavg()[0]
    out = measure(plan)
    header = (f"Generated by `python benchmarks/limits.py`{' --quick' if args.quick else ''}: "
              f"{time.perf_counter() - t0:.0f} s, load average {load0:.1f} at start, "
              f"{os.getloadavg()[0]:.1f} at end (2 CPU cores, shared). Every point built with "
              "force=True; the limits are in `jaxpic/stability.py` and `docs/limits.md`.")
    (results / "limits.json").write_text(json.dumps(out, indent=1))
    (results / "limits.md").write_text(table(out, plan["t_end"], header))
    print(table(out, plan["t_end"], header))


if __name__ == "__main__":
    main()
