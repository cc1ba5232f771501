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
* **ppc**: particles per cell in the light fluid, ρ1 = p (the loader puts ρ particles in a cell
  of density ρ), with the scene otherwise self-similar: ρ2 = 4.1 p and pm_top = 8 p, so every
  pressure scales with p and the theory and c_max are the default's (p = 3); only the particle
  count changes. The paper's scheme (CIC, dt = 0.1) and the θ-scheme (dt = 0.1).
* **ratio**: the density ratio ρ2/ρ1 with the light fluid's ρ1 = 3 (its default) and the
  other knobs at their defaults (pm_top = 24); both schemes. Plus the issue's own point,
  ρ1 = 0.5 alone (both axes at once).

The ppc, ratio and dtype points run the adiabatic scheme at dt = min(0.1, 1/c_max) (C ≤ 1, clear
of the Courant limit as c_max rises) unless the point sets dt, the θ-scheme at dt = 0.1, to
t = max(100, 6 e-folds of theory) (at most 400).
* **dtype**: float32 against float64, the paper's scheme at dt = 0.1 and the θ-scheme
  at its solver tolerances ``tol`` (the largest divergence and the iterations it took); float32
  points first, since float64 switches ``jax_enable_x64`` on for the process.

Run: ``python benchmarks/limits.py`` (≈45 minutes on 2 shared CPU cores), ``--only ppc,ratio``
to rerun some sections (the others are kept from ``limits.json``), ``--new`` to run only the
ppc, ratio and dtype points that ``limits.json`` lacks, ``--quick`` for a smoke run
(a point of each, short). Writes ``benchmarks/results/limits.md`` and the raw rows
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
# (p, n_row): None is the loader's default; (0.5, 64) puts the light rows 2 cells apart, not 4.
PPC = {"adiabatic": tuple((p, None) for p in (0.25, 0.5, 1, 2, 3, 8, 16, 64)) + ((0.5, 64),),
       "incompressible": tuple((p, None) for p in (0.25, 0.5, 1, 2, 3, 8, 16))}
# (ρ1, ρ2, n_row): the ratio at the light fluid's default ρ1 = 3, the issue's ρ1 = 0.5 alone, and
# some of them again with the light fluid's rows a cell apart (n_row = nx ρ1; None: the default).
# (ρ2 = 90 and 300 with the default n_row put the light rows 4.5 and 8.2 cells apart, and c_max
# at 87 and 57 asks for 9000 and 5700 steps: not run.)
RATIO = {"adiabatic": ((3, 3.3, None), (3, 4.5, None), (3, 6, None), (3, 12.3, None), (3, 30, None),
                       (0.5, 12.3, None), (3, 90, 192), (3, 300, 192), (0.5, 12.3, 32)),
         "incompressible": ((3, 3.3, None), (3, 12.3, None), (3, 90, 192))}
DTYPE = {"adiabatic": ({"dt": 0.1},), "incompressible": ({"tol": 1e-6}, {"tol": 1e-8})}
SECTIONS = ("courant", "interface", "mode", "waves", "ppc", "ratio", "dtype")

QUICK = dict(courant={("brunel", "cic"): (0.3,)}, long={}, interface=((3, 4),), modes={"cic": (30,)},
             wave_courant=(1.95,), ppc={"adiabatic": ((0.5, None),)}, ratio={"adiabatic": ((3, 90, 192),)},
             dtype={"adiabatic": ({"dt": 0.1},)}, t_end=20.0)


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
    if "solver_residual" in d:  # the θ-scheme's projection: the worst of the run
        row.update(residual=float(max(d["solver_residual"][1:])),
                   iterations=int(max(d["solver_iterations"][1:])))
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


def _rate_point(t_end: float, **kw) -> dict:
    """An RT point for the ppc, ratio and dtype sections: the adiabatic scheme at dt = min(0.1,
    1/c_max) unless ``dt`` is given, run to max(``t_end``, 6 e-folds of theory)."""
    if kw.get("scheme") != "incompressible" and "dt" not in kw:
        c_max = _rt(dt=0.05, **kw).settings["courant_number"] / 0.05
        kw["dt"] = min(0.1, math.floor(1e3 / c_max) / 1e3)
    scene = _rt(**{"dt": 0.1} | kw)
    horizon = max(t_end, min(4 * t_end, 6.0 / scene.theory["growth_rate"]))
    n_row = scene.settings["n_row"]
    return dict(dt=round(float(scene.params.dt), 6), t_end=horizon, n_particles=scene.settings["n_particles"],
                n_row=n_row, light_rows=n_row / (scene.settings["nx"] * scene.settings["rho1"]),
                courant=scene.settings.get("courant_number"), **run_point(scene, horizon, fit=True))


def _have(rows, **key) -> bool:
    return any(all(r.get(k) == v for k, v in key.items()) for r in rows)


def measure(plan: dict, only=SECTIONS, kept=None) -> dict:
    """The rows of the sections ``only``; with ``kept`` (rows of an earlier run), the ppc, ratio
    and dtype sections keep those and run only the points they lack."""
    from jaxpic.scenes import magnetosonic_wave, sound_wave

    t_end = plan["t_end"]
    kept = kept or {}
    out = {name: list(kept.get(name, [])) if name in ("ppc", "ratio", "dtype") else [] for name in only}
    for (forces, shape), dts in plan["courant"].items() if "courant" in only else ():
        for dt in dts:
            scene = _rt(forces=forces, shape=shape, dt=dt)
            for horizon in (t_end, 2 * t_end) if dt in plan["long"].get((forces, shape), ()) else (t_end,):
                row = dict(forces=forces, shape=shape, dt=dt, t_end=horizon,
                           courant=scene.settings["courant_number"],
                           **run_point(scene, horizon, fit=forces == "energy"))
                out["courant"].append(row)
                print("courant", row, flush=True)
    for y_int, y_size in plan["interface"] if "interface" in only else ():
        row = dict(y_int=y_int, y_size=y_size, wall=min(y_int, 64 - y_int),
                   **run_point(_rt(y_int=float(y_int), y_size=float(y_size), dt=0.1), t_end, fit=True))
        out["interface"].append(row)
        print("interface", row, flush=True)
    for shape, modes in plan["modes"].items() if "mode" in only else ():
        for m in modes:
            row = dict(shape=shape, mode=m, wavelength=64 / m,
                       **run_point(_rt(shape=shape, mode=m, dt=0.1), t_end, fit=True))
            out["mode"].append(row)
            print("mode", row, flush=True)
    waves = (("sound", sound_wave, 1.0), ("magnetosonic", magnetosonic_wave, math.sqrt(2.0)))
    for name, fn, c_max in waves if "waves" in only else ():
        for shape in ("ngp", "cic", "tsc"):
            for c in plan["wave_courant"]:
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore")
                    scene = fn(shape=shape, dt=c / c_max, force=True)
                row = dict(wave=name, shape=shape, courant=c, **run_point(scene, 0.7 * t_end, fit=False))
                out["waves"].append(row)
                print("waves", row, flush=True)
    for scheme, ppcs in plan["ppc"].items() if "ppc" in only else ():
        for p, n_row in ppcs:
            if _have(out["ppc"], scheme=scheme, ppc=p, n_row_set=n_row):
                continue
            row = dict(scheme=scheme, ppc=p, n_row_set=n_row, **_rate_point(
                t_end, scheme=scheme, rho1=float(p), rho2=4.1 * p, pm_top=8.0 * p, n_row=n_row))
            out["ppc"].append(row)
            print("ppc", row, flush=True)
    for scheme, pairs in plan["ratio"].items() if "ratio" in only else ():
        for rho1, rho2, n_row in pairs:
            if _have(out["ratio"], scheme=scheme, rho1=rho1, rho2=rho2, n_row_set=n_row):
                continue
            row = dict(scheme=scheme, rho1=rho1, rho2=rho2, n_row_set=n_row,
                       **_rate_point(t_end, scheme=scheme, rho1=float(rho1), rho2=float(rho2), n_row=n_row))
            out["ratio"].append(row)
            print("ratio", row, flush=True)
    for dtype in ("float32", "float64") if "dtype" in only else ():  # float64 turns x64 on: last
        for scheme, points in plan["dtype"].items():
            for kw in points:
                if _have(out["dtype"], scheme=scheme, dtype=dtype, tol=kw.get("tol"), dt=kw.get("dt", 0.1)):
                    continue
                row = dict(scheme=scheme, dtype=dtype, tol=kw.get("tol"),
                           **_rate_point(t_end, scheme=scheme, dtype=dtype, **kw))
                out["dtype"].append(row)
                print("dtype", row, flush=True)
    for name, order in (("ppc", lambda r: (r["scheme"], r["n_row_set"] is not None, r["ppc"])),
                        ("ratio", lambda r: (r["scheme"], r["n_row_set"] is not None, -r["rho1"], r["rho2"]))):
        if name in out:
            out[name].sort(key=order)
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
    lines += ["", "## Particles per cell in the light fluid (RT 64², ρ1 = p, ρ2 = 4.1 p, pm_top = 8 p: "
              "the default scene at p = 3, self-similar in p)", "",
              "| scheme | ppc ρ1 | particles | light rows apart, cells | dt | to t | outcome |",
              "|---|---|---|---|---|---|---|"]
    lines += [f"| {r['scheme']} | {r['ppc']:g} | {r['n_particles']} | {r['light_rows']:.2f} | {r['dt']:g} | "
              f"{r['t_end']:.0f} | {_outcome(r)} |" for r in out["ppc"]]
    lines += ["", "## Density ratio (RT 64², ρ1 = 3 unless shown, pm_top = 24; adiabatic dt = "
              "min(0.1, 1/c_max))", "",
              "| scheme | ρ1 | ρ2 | ratio | n_row | light rows apart, cells | particles | dt | C | to t | outcome |",
              "|---|---|---|---|---|---|---|---|---|---|---|"]
    lines += [f"| {r['scheme']} | {r['rho1']:g} | {r['rho2']:.4g} | {r['rho2'] / r['rho1']:.3g} | "
              f"{r['n_row']} | {r['light_rows']:.2f} | {r['n_particles']} | {r['dt']:g} | "
              f"{'' if r['courant'] is None else format(r['courant'], '.2f')} | {r['t_end']:.0f} | "
              f"{_outcome(r)} |" for r in out["ratio"]]
    lines += ["", "## float32 against float64 (RT 64², defaults)", "",
              "| scheme | dtype | dt | tol | largest max|div U| | most iterations | outcome |",
              "|---|---|---|---|---|---|---|"]
    lines += [f"| {r['scheme']} | {r['dtype']} | {r['dt']:g} | {'' if r['tol'] is None else format(r['tol'], 'g')} | "
              f"{format(r['residual'], '.2g') if 'residual' in r else ''} | {r.get('iterations', '')} | "
              f"{_outcome(r)} |" for r in out["dtype"]]
    return "\n".join(lines) + "\n"


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="a point of each, short (smoke run)")
    parser.add_argument("--new", action="store_true",
                        help="run only the ppc, ratio and dtype points that limits.json lacks")
    parser.add_argument("--only", default=",".join(SECTIONS),
                        help=f"comma-separated sections to (re)run, of {', '.join(SECTIONS)}; the "
                             "others are kept from limits.json")
    args = parser.parse_args(argv)
    only = tuple(args.only.split(","))
    if set(only) - set(SECTIONS):
        parser.error(f"--only takes sections of {', '.join(SECTIONS)}; got {args.only!r}")
    plan = (QUICK if args.quick else
            dict(courant=COURANT, long=LONG, interface=INTERFACE, modes=MODES,
                 wave_courant=WAVE_COURANT, ppc=PPC, ratio=RATIO, dtype=DTYPE, t_end=100.0))
    results = HERE / "results" / ("quick" if args.quick else "")
    results.mkdir(parents=True, exist_ok=True)
    kept = json.loads((results / "limits.json").read_text()) if (results / "limits.json").exists() else {}
    t0, load0 = time.perf_counter(), os.getloadavg()[0]
    out = {name: kept.get(name, []) for name in SECTIONS} | measure(plan, only, kept if args.new else None)
    rerun = ("" if only == SECTIONS else f" --only {args.only}") + (" --new" if args.new else "")
    header = (f"Generated by `python benchmarks/limits.py{' --quick' if args.quick else ''}{rerun}`: "
              f"{time.perf_counter() - t0:.0f} s, load average {load0:.1f} at start, "
              f"{os.getloadavg()[0]:.1f} at end (2 CPU cores, shared)"
              + ("" if not rerun else "; the other sections are kept from the previous run")
              + ". Every point built with force=True; the limits are in `jaxpic/stability.py` and "
              "`docs/limits.md`.")
    (results / "limits.json").write_text(json.dumps(out, indent=1))
    (results / "limits.md").write_text(table(out, plan["t_end"], header))
    print(table(out, plan["t_end"], header))


if __name__ == "__main__":
    main()
