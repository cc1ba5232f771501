"""Time to solution with a pair law: the incompressible θ-scheme's Rayleigh–Taylor against the
adiabatic (paper's) scheme's, at equal error.

The paper's RT (m = 1, ρ 3 / 12.3, float32, CIC, the interface at ny/2) with the weak one-fluid
repulsive law ``soft``, A = 0.05, r_eq = 0.7, grid coupling (the paper's), ``sr_start=paper``,
to t = 100, diagnostics every 0.5 time units (or every step where dt is larger), the growth rate
measured as ``jaxpic run`` prints it (``measure_growth`` on the m = 1 mode amplitude, its window
found from the data). The law is one-fluid (no labels), so its static σ is nil and each scheme
is judged against its own σ = 0 theory (``scene.theory["growth_rate"]``: adiabatic, the
compressible theory with B_z; incompressible, the diffuse incompressible one), the choices of
``benchmarks/incompressible.py``, which makes the same comparison without pairs.

Default points (32 x 32): adiabatic at dt = 0.2 (its largest dt that the Courant check passes;
0.3 is refused); incompressible (CG, tol 1e-6 at dt ≤ 1, 1e-5 above: the float32 tolerance of
``docs/incompressible.md``) at dt = 0.5, 1, 2 (the grid coupling's pair step ω dt is 0.47 at
dt = 1, so 2 is inside its limit 1.5; the grid coupling is projected once per step, no
``sr_substeps``). ``--extra``: adiabatic 32² at dt = 0.1, incompressible 64² at dt = 2 and
adiabatic 64² at dt = 0.2 (the dearest: 500 steps of 31,482 particles with their list).

Each point: the error against its own theory, and the wall time of the whole ``simulate`` call
once compiled (the time to solution; ``REPEATS`` warm call(s) after a first, compiling one,
which is recorded beside it), the run in one compiled chunk as ``benchmarks/incompressible.py``
has it. A list that overflows is reallocated and the chunk rerun (``simulate``), so the cold call
holds every overflow's recompile and rerun; the warm call starts from the list the cold one ended
on and has none (its ``warm_reallocations``, recorded, is 0). For each target error the cheapest
run of each scheme within it is picked and the ratio of their wall times is the speed-up.

A stiff point (``--stiff``): A = 10 (ω = 3.6 √A ≈ 11), direct coupling, sub-cycled so that each
sub-step's ω τ stays below 1 (adiabatic dt = 0.1, n = 4; incompressible dt = 0.5, n = 8), 32²
only; its growth against the same σ = 0 theory says how far a stiff one-fluid law is from being
"weak", and its wall time what sub-cycling costs.

Run: ``python benchmarks/stiff_pairs.py [--extra] [--stiff]`` (the default ≈ 30 min on 2
cores shared at load 10; one point: ``--only adiabatic:32:0.2`` or ``incompressible:32:0.5:10``).
Writes ``benchmarks/results/stiff_pairs.{md,json}``;
``benchmarks/tradeoff.py --replot`` then adds the 64² points to ``tradeoff.png``.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import sys
import time
import warnings
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
OUT = HERE / "results"
T_END = 100.0
SAVE_INTERVAL = 0.5
REPEATS = 1
LAW = dict(short_range="soft", sr_amplitude=0.05, r_eq=0.7, sr_coupling="grid")
STIFF = dict(short_range="soft", sr_amplitude=10.0, r_eq=0.7, sr_coupling="direct")
# (scheme, grid, dt): the default sweep, and the dearer points of --extra
POINTS = [("adiabatic", 32, 0.2), ("incompressible", 32, 0.5), ("incompressible", 32, 1.0),
          ("incompressible", 32, 2.0)]
EXTRA = [("adiabatic", 32, 0.1), ("incompressible", 64, 2.0), ("adiabatic", 64, 0.2)]
STIFF_POINTS = (("adiabatic", 32, 0.1, 4), ("incompressible", 32, 0.5, 8))
TARGETS = (0.03, 0.05)


def _timed(fn):
    t0 = time.perf_counter()
    out = fn()
    return time.perf_counter() - t0, out


def scene_of(scheme, n, dt, law=LAW, substeps=1):
    from jaxpic.scenes import rayleigh_taylor

    kw = {}
    if scheme == "incompressible":
        kw = dict(scheme="incompressible", tol=1e-6 if dt <= 1.0 else 1e-5)
    if substeps > 1:
        kw["sr_substeps"] = substeps
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        scene = rayleigh_taylor(nx=n, ny=n, y_int=n / 2, dt=dt, **law, **kw)
    return scene, sorted({str(w.message).split(";")[0].split(" (")[0] for w in caught})


def run_one(scheme, n, dt, law=LAW, substeps=1, repeats=REPEATS):
    from jaxpic import neighbors
    from jaxpic.diagnostics import measure_growth
    from jaxpic.simulate import NonFiniteError, simulate

    scene, warned = scene_of(scheme, n, dt, law, substeps)
    save_every = max(1, round(SAVE_INTERVAL / dt))
    n_steps = int(round(T_END / dt))
    n_steps -= n_steps % save_every
    theory = float(scene.theory["growth_rate"])
    row = dict(scheme=scheme, grid=n, dt=dt, sr_amplitude=law["sr_amplitude"],
               sr_coupling=law["sr_coupling"], sr_substeps=substeps,
               n_particles=int(scene.state.x.shape[0]), n_steps=n_steps, theory=theory,
               pair_step=scene.settings.get("pair_step"), warnings=warned, status="ok",
               growth=np.nan, error=np.nan, window=None, efolds=np.nan, spread=np.nan,
               fit_warnings=[], wall=np.nan, wall_cold=np.nan, reallocations=0,
               rebuilds_per_step=np.nan, load=os.getloadavg()[0])
    go = lambda sc: simulate(sc, n_steps, save_every=save_every, chunk=n_steps, progress=False)  # noqa: E731
    try:
        row["wall_cold"], res = _timed(lambda: go(scene))
    except NonFiniteError as err:
        return row | dict(status=f"non-finite at step {err.step}")
    # the warm call starts from the list the cold call ended on (the same reallocations at the
    # same start, so the same shapes and the cold call's compile): no overflow reruns in it
    nbrs = scene.state.neighbors
    for _ in res.reallocations:
        nbrs = neighbors.reallocate(scene.config.sr_neighbors, nbrs, scene.state.x)
    grown = dataclasses.replace(scene, state=dataclasses.replace(scene.state, neighbors=nbrs))
    walls = [_timed(lambda: go(grown)) for _ in range(repeats)]
    row["wall"] = min(w for w, _ in walls)
    row["warm_reallocations"] = max(len(r.reallocations) for _, r in walls)
    d = res.diagnostics
    row["reallocations"] = len(res.reallocations)
    if "neighbor_rebuilds" in d:
        row["rebuilds_per_step"] = float(d["neighbor_rebuilds"][-1]) / n_steps
    try:
        fit = measure_growth(d["t"], d["mode_amplitude"], d["kinetic_energy"])
    except ValueError as err:
        return row | dict(status=f"no fit: {err}"[:160])
    return row | dict(growth=fit["growth_rate"], error=fit["growth_rate"] / theory - 1.0,
                      window=[float(x) for x in fit["t_window"]], efolds=fit["efolds"],
                      spread=fit["growth_rate_spread"], fit_warnings=fit["warnings"])


def cheapest(rows, scheme, target):
    ok = [r for r in rows if r["scheme"] == scheme and r["sr_amplitude"] == LAW["sr_amplitude"]
          and r["status"] == "ok" and abs(r["error"]) <= target]
    return min(ok, key=lambda r: r["wall"]) if ok else None


def label(r):
    sub = f", n = {r['sr_substeps']}" if r["sr_substeps"] > 1 else ""
    return f"{r['scheme']} {r['grid']}² dt {r['dt']:g}{sub}"


def write(rows):
    lines = ["# RT with a pair law: incompressible θ-scheme against the adiabatic scheme at equal error",
             "", "Generated by `python benchmarks/stiff_pairs.py` (each row's own command in the "
             "json): the paper's RT (m = 1, float32, CIC) to t = 100 with "
             "`short_range=soft`, r_eq 0.7, `sr_start=paper`, each scheme judged against its own "
             "σ = 0 theory (the law is one-fluid). Wall: the whole `simulate` call once compiled "
             f"(best of {REPEATS} warm calls; the compiling first call beside it). Load: the "
             f"1-minute load average when the point started ({os.cpu_count()} CPU cores, shared).",
             "", "| scheme | grid | A | coupling | dt | n | steps | pair check | growth | theory | error "
             "| window | wall s | wall s (cold) | list rebuilds / step | load |",
             "|" + " --- |" * 16]
    for r in rows:
        ok = r["status"] == "ok"
        lines.append(
            f"| {r['scheme']} | {r['grid']}² | {r['sr_amplitude']:g} | {r['sr_coupling']} | "
            f"{r['dt']:g} | {r['sr_substeps']} | {r['n_steps']} | "
            + (f"{r['pair_step']:.2f}" if r["pair_step"] is not None else "-") + " | "
            + (f"{r['growth']:.4f} | {r['theory']:.4f} | {100 * r['error']:+.1f}% | "
               f"{r['window'][0]:.0f}–{r['window'][1]:.0f} | " if ok else
               f"{r['status']} | {r['theory']:.4f} | | | ")
            + f"{r['wall']:.1f} | {r['wall_cold']:.1f} | "
            + ("-" if np.isnan(r["rebuilds_per_step"]) else f"{r['rebuilds_per_step']:.2f}")
            + f" | {r['load']:.1f} |")
    lines += ["", "## At equal error (A = 0.05)", "",
              "| target | adiabatic: cheapest within | wall s | incompressible: cheapest within | "
              "wall s | speed-up |", "|" + " --- |" * 6]
    for target in TARGETS:
        a, i = cheapest(rows, "adiabatic", target), cheapest(rows, "incompressible", target)
        cell = lambda r: (f"{label(r)} ({100 * r['error']:+.1f}%) | {r['wall']:.1f}"  # noqa: E731
                          if r else "none | -")
        ratio = f"{a['wall'] / i['wall']:.1f}×" if a and i else "-"
        lines.append(f"| {100 * target:g} % | {cell(a)} | {cell(i)} | {ratio} |")
    lines += ["", "Pair check: the number the scene's pair-period check passed (ω dt/n, where ω is the "
              "cheap bound where that sufficed, else the exact ω; limit 1.5). Wall times are of "
              "two CPU cores shared with other sessions at load 8-10 (several times a quiet "
              "machine's); points run one after another, except where a row's command says it "
              "ran beside the sweep, so a ratio is good to some 30 %. Cold: the first call, "
              "with its compile and every overflow's recompile and rerun of the whole run (the "
              "clumping at the roll-up grows the cells' occupancy from 16 to 25-39)."]
    notes = sorted({w for r in rows for w in r["warnings"]})
    if notes:
        lines += ["", "Warnings the scenes gave: " + " / ".join(notes) + "."]
    (OUT / "stiff_pairs.md").write_text("\n".join(lines) + "\n")


def _all_points():
    return ([(s, n, dt, LAW, 1) for s, n, dt in POINTS + EXTRA]
            + [(s, n, dt, STIFF, k) for s, n, dt, k in STIFF_POINTS])


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--stiff", action="store_true", help="also the A = 10 sub-cycled points")
    parser.add_argument("--extra", action="store_true", help="also the EXTRA points (64², dt 0.1)")
    parser.add_argument("--only", nargs="+", default=None, metavar="SCHEME:GRID:DT[:A]",
                        help="run just these points and merge them into the existing json")
    args = parser.parse_args(argv)
    points = [p for p in _all_points() if (p[0], p[1], p[2]) in POINTS and p[3] is LAW]
    if args.extra:
        points += [p for p in _all_points() if (p[0], p[1], p[2]) in EXTRA and p[3] is LAW]
    if args.stiff:
        points += [p for p in _all_points() if p[3] is STIFF]
    path = OUT / "stiff_pairs.json"
    old = json.loads(path.read_text()) if path.exists() else {"rows": [], "commands": []}
    rows = []
    if args.only:
        want = {(s, int(n), float(dt), float(a[0]) if a else LAW["sr_amplitude"])
                for s, n, dt, *a in (p.split(":") for p in args.only)}
        points = [p for p in _all_points() if (*p[:3], p[3]["sr_amplitude"]) in want]
        rows = [r for r in old["rows"] if (r["scheme"], r["grid"], r["dt"], r["sr_amplitude"]) not in want]
    command = "python benchmarks/stiff_pairs.py " + " ".join(sys.argv[1:] if argv is None else argv)
    for s, n, dt, law, k in points:
        rows.append(run_one(s, n, dt, law, k))
        r = rows[-1]
        print(f"{label(r)} A {r['sr_amplitude']:g}: {r['status']}, error {100 * r['error']:+.1f}%, "
              f"wall {r['wall']:.1f} s (cold {r['wall_cold']:.1f}), load {r['load']:.1f}", flush=True)
        r["command"] = command.strip()
        order = {(s, n, dt, law["sr_amplitude"]): i for i, (s, n, dt, law, _) in enumerate(_all_points())}
        rows.sort(key=lambda r: order.get((r["scheme"], r["grid"], r["dt"], r["sr_amplitude"]), 99))
        OUT.mkdir(exist_ok=True)  # written after every point: a long sweep keeps what it has
        path.write_text(json.dumps(dict(python=sys.version.split()[0], rows=rows), indent=1,
                                   allow_nan=True))
        write(rows)
    print((OUT / "stiff_pairs.md").read_text())


if __name__ == "__main__":
    main()
