"""Grid convergence of the Rayleigh–Taylor growth rate at fixed physics.

The paper's RT scene is refined by scaling every length by s in cell units,

    rayleigh_taylor(nx=64 s, ny=64 s, y_int=32 s, y_size=4 s, g=0.05/s, mode=m),

which keeps the particles per cell, ``pm_top`` and the pressure level (g·L is invariant), so the
physics is the same and only the resolution changes: the grid spacing in units of the paper's
cell is h = 1/s and the particle count grows as s². Times in code units scale as s and growth
rates as 1/s, so each run runs to t = 70 s (saves every 0.5 s time units) and is compared with its
own ``scene.theory["growth_rate"]``, read at run time. dt = 0.05 for all (constant Courant
number; the trade-off benchmark shows the time-step error is negligible at this dt).

For s ∈ (0.5, 1, 2) × m ∈ (1, 2) with CIC, and TSC at s ∈ (0.5, 1) × m ∈ (1, 2) plus s = 2,
m = 1 (TSC s = 2, m = 2 is left out to stay under 6 minutes), ``jaxpic.simulate`` runs the scene
and ``jaxpic.diagnostics.measure_growth`` fits the m-th harmonic of v_y (and √KE over the same
window). Each rate gets a rough uncertainty, its change when the fit window ends earlier. The relative error e(s) = measured / theory − 1; between successive s the
observed order is p = log2(e(s) / e(2s)), where both errors have the same sign. With three levels
the self-convergence order log2((r(½) − r(1)) / (r(1) − r(2))) of the normalised rate r = γ s is
given as well: it does not need the theory, so if it agrees with the order against theory the
runs are converging to that theory and not to something else.

Run: ``python benchmarks/convergence.py`` (≈5 minutes on 2 CPU cores), ``--quick`` for a smoke
run (s = 0.5, m = 1, shorter). Writes ``benchmarks/results/convergence.md``, ``convergence.png``
and the raw rows with their saved time series ``convergence.json`` (``results/quick/`` with
``--quick``);
``--replot`` redraws the plot from the JSON.
"""

from __future__ import annotations

import argparse
import itertools
import json
import math
import os
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent

DT = 0.05
SAVE_INTERVAL = 0.5  # time units between diagnostics at s = 1 (scaled by s)
T_END = 70.0  # at s = 1 (scaled by s)

# TSC at s = 2 only for m = 1 (≈2 minutes alone; m = 2 as well would pass 6 minutes in all).
FULL = dict(runs=[("cic", s, m) for s in (0.5, 1, 2) for m in (1, 2)]
            + [("tsc", s, m) for s in (0.5, 1) for m in (1, 2)] + [("tsc", 2, 1)], t_end=T_END)
QUICK = dict(runs=[("cic", 0.5, 1)], t_end=30.0)

MEASURES = (("error", "mode"), ("error_ke", "sqrt KE"))
SPREAD_FRACTIONS = (0.6, 0.7, 0.8, 0.9)  # window ends, as fractions of the chosen one
# sqrt KE normally grows *slower* than the mode (it holds non-growing motion too: -6..-13% here);
# a sqrt KE rate above the mode rate by more than this flags energy growing elsewhere.
KE_EXCESS = 0.03


def window_spread(t, amp, window, theory: float) -> float:
    """How much the mode-amplitude rate moves if the fit window ends earlier.

    max |γ(0, f T) − γ(0, T)| / theory over f in SPREAD_FRACTIONS, T the chosen window end: a
    rough uncertainty of the measured rate (the saved signal carries oscillations the fit
    window averages over); errors that differ by less than it are not resolved.
    """
    from jaxpic.diagnostics import fit_exponential

    t0, t1 = window
    g_full, _ = fit_exponential(t, amp, t0, t1)
    out = 0.0
    for f in SPREAD_FRACTIONS:
        try:
            g, _ = fit_exponential(t, amp, t0, t0 + f * (t1 - t0))
        except ValueError:
            continue
        out = max(out, abs(g - g_full) / theory)
    return out


def scene_for(shape: str, s: float, m: int):
    """The paper's RT scene with every length scaled by s (cells), same physics."""
    from jaxpic.scenes import rayleigh_taylor

    n = round(64 * s)
    if not math.isclose(n, 64 * s):
        raise ValueError(f"64 s must be an integer number of cells; got s = {s}.")
    return rayleigh_taylor(nx=n, ny=n, y_int=32.0 * s, y_size=4.0 * s, g=0.05 / s, mode=m,
                           dt=DT, shape=shape)


def run_one(shape: str, s: float, m: int, t_end: float) -> dict:
    import jaxpic
    from jaxpic.diagnostics import measure_growth

    t0 = time.perf_counter()
    scene = scene_for(shape, s, m)
    setup = time.perf_counter() - t0
    save_every = max(1, round(SAVE_INTERVAL * s / DT))
    n_steps = save_every * math.ceil(round(t_end * s / DT, 6) / save_every)
    theory = float(scene.theory["growth_rate"])
    row = dict(shape=shape, s=s, m=m, nx=scene.settings["nx"], ny=scene.settings["ny"],
               n_particles=int(scene.settings["n_particles"]), dt=DT, n_steps=n_steps,
               save_every=save_every, t_run=n_steps * DT, theory=theory,
               theory_phys=theory * s, status="ok", growth=np.nan, growth_ke=np.nan,
               error=np.nan, error_ke=np.nan, spread=np.nan, window=None, window_phys=None,
               residual=np.nan, note="", wall_setup=setup, series=None)
    t1 = time.perf_counter()
    try:
        res = jaxpic.simulate(scene, n_steps, save_every=save_every, chunk=n_steps, progress=False)
    except jaxpic.NonFiniteError as err:
        row.update(status="unstable", note=str(err).split(": ", 1)[-1].split(". Try")[0])
        res = None
    row["wall"] = time.perf_counter() - t1
    if res is not None:
        d = res.diagnostics
        row["series"] = {k: np.asarray(d[k], float).tolist()
                         for k in ("t", "mode_amplitude", "kinetic_energy")}
        try:
            fit = measure_growth(d["t"], d["mode_amplitude"], d["kinetic_energy"])
        except (ValueError, FloatingPointError) as err:
            row.update(status="no fit", note=str(err))
        else:
            w = fit["t_window"]
            row.update(growth=fit["growth_rate"], growth_ke=fit["growth_rate_kinetic"],
                       window=w, window_phys=(w[0] / s, w[1] / s), residual=fit["residual"],
                       error=fit["growth_rate"] / theory - 1.0,
                       error_ke=fit["growth_rate_kinetic"] / theory - 1.0,
                       spread=window_spread(d["t"], d["mode_amplitude"], w, theory))
    return row


def label(r) -> str:
    return f"{r['shape']} s={r['s']:g} m={r['m']}"


def orders(rows):
    """Observed orders between successive s for each (shape, m, measure)."""
    out = []
    ok = [r for r in rows if r["status"] == "ok"]
    for shape in sorted({r["shape"] for r in ok}):
        for m in sorted({r["m"] for r in ok}):
            series = sorted((r for r in ok if r["shape"] == shape and r["m"] == m),
                            key=lambda r: r["s"])
            for key, name in MEASURES:
                for a, b in itertools.pairwise(series):
                    ea, eb = a[key], b[key]
                    if ea == 0 or eb == 0 or np.sign(ea) != np.sign(eb):
                        p, why = np.nan, "sign change" if ea * eb < 0 else "zero error"
                    else:
                        p, why = math.log(ea / eb) / math.log(b["s"] / a["s"]), ""
                    resolved = (abs(ea - eb) > a["spread"] + b["spread"]) if key == "error" \
                        else None
                    out.append(dict(shape=shape, m=m, measure=name, s_coarse=a["s"],
                                    s_fine=b["s"], e_coarse=ea, e_fine=eb, order=p, note=why,
                                    resolved=resolved))
                if len(series) >= 3 and key == "error":
                    # self-convergence of r = gamma * s (the physical-unit rate), three levels
                    r_ = [x["growth"] * x["s"] for x in series[-3:]]
                    d1, d2 = r_[0] - r_[1], r_[1] - r_[2]
                    ratio = series[-2]["s"] / series[-3]["s"]
                    if d1 * d2 > 0:
                        p, why = math.log(d1 / d2) / math.log(ratio), ""
                    else:
                        p, why = np.nan, "differences change sign"
                    out.append(dict(shape=shape, m=m, measure="mode, self (3 levels)",
                                    s_coarse=series[-3]["s"], s_fine=series[-1]["s"],
                                    e_coarse=d1 / (r_[1]), e_fine=d2 / (r_[1]), order=p,
                                    note=why, resolved=None))
    return out


def _table(header, body, markdown: bool):
    widths = [max(len(x[i]) for x in [header] + body) for i in range(len(header))]
    if markdown:
        lines = [header, ["---"] * len(header)] + body
        return ["| " + " | ".join(c.ljust(w) for c, w in zip(x, widths)) + " |" for x in lines]
    lines = ["  ".join(c.ljust(w) for c, w in zip(x, widths)) for x in [header] + body]
    lines.insert(1, "-" * len(lines[0]))
    return lines


def run_table(rows, markdown: bool):
    header = ["s", "grid", "particles", "shape", "m", "status", "growth (mode)", "theory",
              "error (mode)", "+- window", "growth (sqrt KE)", "error (sqrt KE)", "fit window",
              "window / s", "steps", "wall s"]
    body = []
    for r in rows:
        ok = r["status"] == "ok"
        body.append([
            f"{r['s']:g}", f"{r['nx']}x{r['ny']}", f"{r['n_particles']:,}", r["shape"],
            str(r["m"]), r["status"],
            f"{r['growth']:.5f}" if ok else "-", f"{r['theory']:.5f}",
            f"{100 * r['error']:+.2f}%" if ok else "-",
            f"{100 * r['spread']:.2f}%" if ok else "-",
            f"{r['growth_ke']:.5f}" if ok else "-",
            f"{100 * r['error_ke']:+.2f}%" if ok else "-",
            f"{r['window'][0]:.0f}-{r['window'][1]:.1f}" if ok else "-",
            f"{r['window_phys'][0]:.0f}-{r['window_phys'][1]:.1f}" if ok else "-",
            str(r["n_steps"]), f"{r['wall']:.1f}",
        ])
    return _table(header, body, markdown)


def order_table(ords, markdown: bool):
    header = ["shape", "m", "measure", "s", "error coarse", "error fine", "observed order",
              "change > +- window"]
    body = []
    for o in ords:
        self_conv = o["measure"].startswith("mode, self")
        body.append([
            o["shape"], str(o["m"]), o["measure"],
            (f"{o['s_coarse']:g}-{o['s_fine'] / 2:g}-{o['s_fine']:g}" if self_conv
             else f"{o['s_coarse']:g} -> {o['s_fine']:g}"),
            f"{100 * o['e_coarse']:+.2f}%", f"{100 * o['e_fine']:+.2f}%",
            (f"{o['order']:.2f}" if np.isfinite(o["order"]) else f"- ({o['note']})"),
            {True: "yes", False: "no", None: ""}[o["resolved"]],
        ])
    return _table(header, body, markdown)


def plot(rows, path: Path, title_note: str = ""):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(8.5, 6))
    markers = {"ngp": "s", "cic": "o", "tsc": "^"}
    colours = {1: "tab:blue", 2: "tab:orange", 3: "tab:green", 4: "tab:red"}
    ok = [r for r in rows if r["status"] == "ok"]
    floor = 1e-5
    all_e = []
    for shape in sorted({r["shape"] for r in ok}):
        for m in sorted({r["m"] for r in ok}):
            series = sorted((r for r in ok if r["shape"] == shape and r["m"] == m),
                            key=lambda r: r["s"])
            if not series:
                continue
            # a small sideways offset per shape keeps the error bars apart
            nudge = {"ngp": 0.96, "cic": 1.0, "tsc": 1.04}.get(shape, 1.0)
            h = np.array([nudge / r["s"] for r in series])
            for key, ls, name in (("error", "-", "mode"), ("error_ke", ":", "sqrt KE")):
                e = np.array([r[key] for r in series])
                ae = np.maximum(np.abs(e), floor)
                all_e += list(ae)
                c = colours.get(m, "0.3")
                ax.plot(h, ae, ls=ls, color=c, lw=1.3 if key == "error" else 1.0,
                        alpha=1.0 if key == "error" else 0.7, zorder=2)
                if key == "error":  # the window spread as an error bar, clipped at the floor
                    sp = np.array([r["spread"] for r in series])
                    ax.errorbar(h, ae, yerr=[np.minimum(sp, ae - floor / 2), sp], fmt="none",
                                ecolor=c, alpha=0.35, capsize=3, zorder=1)
                for hi, ei, ai in zip(h, e, ae):  # filled: error > 0, open: error < 0
                    ax.scatter(hi, ai, marker=markers.get(shape, "o"), s=55 if key == "error" else 30,
                               facecolors=c if ei > 0 else "white", edgecolors=c,
                               linewidths=1.4, zorder=3)
    if all_e:
        hs = np.array(sorted({1.0 / r["s"] for r in ok}))
        # guide lines through the geometric middle of the points at the coarsest spacing
        h0 = hs.max()
        e0 = math.exp(np.mean(np.log([max(abs(r["error"]), floor) for r in ok
                                      if math.isclose(1.0 / r["s"], h0)])))
        hh = np.array([hs.min() / 1.2, h0 * 1.2])
        ax.plot(hh, e0 * (hh / h0) ** 2, color="0.2", lw=1.0, ls="--", label="slope 2")
        ax.plot(hh, e0 * (hh / h0) ** 1, color="0.6", lw=0.8, ls="-.", label="slope 1")
        ax.set_ylim(max(min(all_e) / 3.0, floor / 2), max(all_e) * 3.0)
    ax.set_xscale("log")
    ax.set_yscale("log")
    if ok:
        hs = sorted({1.0 / r["s"] for r in ok})
        ax.set_xticks(hs)
        ax.set_xticklabels([f"{x:g}" for x in hs])
        ax.minorticks_off()
    ax.set_xlabel("grid spacing h = 1/s  (units of the paper's cell)")
    ax.set_ylabel("|growth rate / theory - 1|")
    ax.set_title("Rayleigh-Taylor growth rate: grid convergence at fixed physics"
                 + (f"\n{title_note}" if title_note else ""), fontsize=10)
    for shape in sorted({r["shape"] for r in ok}):
        ax.scatter([], [], marker=markers.get(shape, "o"), facecolors="none", edgecolors="0.3",
                   label=shape)
    for m in sorted({r["m"] for r in ok}):
        ax.plot([], [], color=colours.get(m, "0.3"), label=f"m = {m}")
    ax.plot([], [], color="0.3", ls="-", label="mode amplitude (bar: window spread)")
    ax.plot([], [], color="0.3", ls=":", label="sqrt KE")
    ax.scatter([], [], marker="o", facecolors="0.3", edgecolors="0.3", label="error > 0")
    ax.scatter([], [], marker="o", facecolors="white", edgecolors="0.3", label="error < 0")
    ax.legend(fontsize=7.5, loc="best", ncol=2)
    ax.grid(True, which="both", alpha=0.25)
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)


def _jsonable(v):
    if isinstance(v, np.generic):
        return v.item()
    if isinstance(v, tuple):
        return list(v)
    return v


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--quick", action="store_true", help="tiny smoke run (under 30 s)")
    parser.add_argument("--out-dir", type=Path, default=None, help="where the outputs go")
    parser.add_argument("--replot", action="store_true",
                        help="redraw convergence.png from the convergence.json of an earlier run")
    args = parser.parse_args(argv)
    plan = QUICK if args.quick else FULL
    out_dir = args.out_dir or HERE / "results" / ("quick" if args.quick else "")
    out_dir.mkdir(parents=True, exist_ok=True)
    if args.replot:
        rows = json.loads((out_dir / "convergence.json").read_text())["runs"]
        plot(rows, out_dir / "convergence.png")
        print(f"redrew {out_dir / 'convergence.png'}")
        return

    t0, load0 = time.perf_counter(), os.getloadavg()[0]
    rows = []
    for shape, s, m in plan["runs"]:
        print(f"  {shape} s={s:g} m={m} ...", end=" ", flush=True)
        t1 = time.perf_counter()
        rows.append(run_one(shape, s, m, plan["t_end"]))
        r = rows[-1]
        print(f"{r['status']}"
              + (f", error {100 * r['error']:+.2f}% (sqrt KE {100 * r['error_ke']:+.2f}%)"
                 if r["status"] == "ok" else "")
              + f" ({time.perf_counter() - t1:.0f} s)", flush=True)
    wall = time.perf_counter() - t0
    ords = orders(rows)

    phys = sorted({(r["m"], round(r["theory_phys"], 6)) for r in rows})
    notes = [
        "theory = scene.theory['growth_rate'] of each run (the compressible linear theory of that "
        "very scene); times s it is " + ", ".join(f"{g:.5f} (m = {m})" for m, g in phys)
        + " at every s, as it should be at fixed physics. error = measured / theory - 1.",
        (f"scene: rayleigh_taylor(nx=ny=64 s, y_int=32 s, y_size=4 s, g=0.05/s, mode=m), "
         f"dt = {DT} for all; runs to t = {plan['t_end']:g} s, diagnostics every "
         f"{SAVE_INTERVAL:g} s time units; 'window / s' is the fit window in s = 1 time units."
         + (" --quick: shorter run, s = 0.5 only (fits are not meaningful)." if args.quick
            else "")),
        ("growth (mode) = measure_growth on the m-th harmonic of v_y, window chosen by the fit "
         "residual (<= 1%); growth (sqrt KE) over the same window (it mixes all modes)."),
        ("observed order = log2(e(s) / e(2s)) where both errors have the same sign; "
         "'mode, self (3 levels)' = log2((r(s1) - r(s2)) / (r(s2) - r(s3))) with r = growth * s, "
         "which needs no theory (its 'error' columns are those differences over r(s2))."),
        ("Refining at fixed particles per cell also multiplies the particle count by 4 per "
         "level, so the error holds both grid and particle-noise parts; they are not separated "
         "here."),
        (f"wall s = the simulate() call (compile, diagnostics, NaN guard; scene setup with its "
         f"theory excluded). Total benchmark {wall:.0f} s; load average {load0:.1f} at start, "
         f"{os.getloadavg()[0]:.1f} at end (shared cores)."),
    ]
    notes.append(
        "+- window = the largest change of the mode rate (over theory) when the fit window ends "
        "at 60-90% of the chosen end: a rough uncertainty of each measured rate. 'change > +- "
        "window' says whether two levels' errors differ by more than their two spreads; an order "
        "from a pair that does not is noise.")
    for r in rows:
        if r["note"]:
            notes.append(f"{label(r)}: {r['status']}: {r['note']}")
        elif r["status"] == "ok" and r["error_ke"] - r["error"] > KE_EXCESS:
            notes.append(
                f"{label(r)}: sqrt KE grows {100 * (r['error_ke'] - r['error']):.0f} points faster "
                "than the mode (it is normally slower): kinetic energy is growing outside the seeded "
                f"mode, and the fit window ends at {r['window_phys'][1]:.0f} s = 1 time units. "
                "This run's rate is contaminated, not a clean point of the convergence sequence.")

    print()
    print("\n".join(run_table(rows, markdown=False)))
    print()
    print("\n".join(order_table(ords, markdown=False)))
    print()
    print("\n".join(notes))

    md = (["# Grid convergence: Rayleigh-Taylor growth rate", "",
           "Generated by `python benchmarks/convergence.py" + (" --quick" if args.quick else "")
           + "`.", "", "![|error| against grid spacing](convergence.png)", "", "## Runs", ""]
          + run_table(rows, markdown=True) + ["", "## Observed order of convergence", ""]
          + order_table(ords, markdown=True) + ["", "## Notes", ""] + [f"- {n}" for n in notes]
          + [""])
    (out_dir / "convergence.md").write_text("\n".join(md))
    plot(rows, out_dir / "convergence.png")
    raw = {"runs": [{k: _jsonable(v) for k, v in r.items()} for r in rows],
           "orders": [{k: _jsonable(v) for k, v in o.items()} for o in ords],
           "wall_s": wall, "load_start": load0, "load_end": os.getloadavg()[0]}
    (out_dir / "convergence.json").write_text(json.dumps(raw, indent=1, allow_nan=True))
    print(f"\nwrote {out_dir / 'convergence.md'}, convergence.png and convergence.json")


if __name__ == "__main__":
    main()
