"""Speed against accuracy for the paper's Rayleigh–Taylor run (m = 1).

For every particle shape (ngp, cic, tsc) × time step (0.05, 0.1, 0.2) × particles per cell (the
paper's, and 4× via ``rho1=3 s, rho2=12.3 s, pm_top=24 s`` with s = 4, which leaves the code-unit
dynamics unchanged) the scene is run to t = 70 with ``jaxpic.simulate.simulate`` (diagnostics
every 0.5 time units, or as near as the step allows), and

* the m = 1 growth rate is measured with ``measure_growth`` on the mode amplitude (and on √KE),
  and compared with the scene's own ``theory["growth_rate"]``, read at run time;
* the cost is the wall time per simulated time unit of the compiled step, best of a few warm
  repeats of a jitted ``trajectory`` (compile excluded), beside the end-to-end wall time of the
  ``simulate`` call (compile and diagnostics included).

A run that goes non-finite is "unstable"; one whose mode amplitude never fits an exponential is
"no fit", and one whose fitted rate is below a tenth of theory's is "no growth". The Pareto front (no other setting is both cheaper and closer to theory) is marked.

Run: ``python benchmarks/tradeoff.py`` (≈4-5 minutes on 2 CPU cores), ``--quick`` for a smoke run.
Writes ``benchmarks/results/tradeoff.md``, ``tradeoff.png`` and the raw rows ``tradeoff.json``
(``results/quick/`` with ``--quick``).
"""

from __future__ import annotations

import argparse
import json
import os
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent

FULL = dict(shapes=("ngp", "cic", "tsc"), dts=(0.05, 0.1, 0.2), scales=(1, 4), t_end=70.0,
            cost_steps=40, repeats=5)
QUICK = dict(shapes=("ngp", "cic"), dts=(0.2,), scales=(1,), t_end=12.0, cost_steps=10, repeats=2)

SAVE_INTERVAL = 0.5  # time units between diagnostics


def _steps(dt: float, t_end: float):
    """(save_every, n_steps): saves as near every SAVE_INTERVAL as dt allows, to t >= t_end."""
    save_every = max(1, round(SAVE_INTERVAL / dt))
    n_blocks = int(np.ceil(round(t_end / dt, 6) / save_every))
    return save_every, n_blocks * save_every


# --forces names: the scheme's forces, and the energy scheme with the order-3 ν-relaxation
# that the README recommends for its Rayleigh–Taylor runs.
VARIANTS = {"brunel": dict(forces="brunel"), "energy": dict(forces="energy", nu=0.0),
            "energy-relaxed": dict(forces="energy", nu=0.5, nu_order=3)}


def _scene(shape, dt, scale, forces="brunel"):
    from jaxpic.scenes import rayleigh_taylor

    return rayleigh_taylor(rho1=3.0 * scale, rho2=12.3 * scale, pm_top=24.0 * scale, dt=dt,
                           shape=shape, **VARIANTS[forces])


def step_cost(scene, n_steps: int, repeats: int) -> float:
    """Seconds per step of the compiled step (best warm repeat of an ``n_steps`` rollout)."""
    import jax

    from jaxpic.schemes import make_step
    from jaxpic.simulate import trajectory

    run = jax.jit(trajectory(make_step(scene.config), n_steps))
    jax.block_until_ready(run(scene.state, scene.params))
    best = float("inf")
    for _ in range(repeats):
        t0 = time.perf_counter()
        jax.block_until_ready(run(scene.state, scene.params))
        best = min(best, time.perf_counter() - t0)
    return best / n_steps


def run_one(shape, dt, scale, plan, step_costs: dict, forces="brunel") -> dict:
    from jaxpic.diagnostics import measure_growth
    from jaxpic.simulate import NonFiniteError, simulate

    scene = _scene(shape, dt, scale, forces)
    save_every, n_steps = _steps(dt, plan["t_end"])
    theory = float(scene.theory["growth_rate"])
    row = dict(forces=forces, shape=shape, dt=dt, scale=scale, n_particles=int(scene.settings["n_particles"]),
               ppc=(3.0 * scale, 12.3 * scale), save_dt=save_every * dt, n_steps=n_steps,
               theory=theory, theory_is_classical=np.isclose(
                   theory, scene.theory.get("growth_rate_classical", np.nan), rtol=1e-12),
               status="ok", growth=np.nan, growth_ke=np.nan, error=np.nan, error_ke=np.nan,
               window=None, residual=np.nan, note="")
    t0 = time.perf_counter()
    try:
        res = simulate(scene, n_steps, save_every=save_every, chunk=n_steps, progress=False)
    except NonFiniteError as err:
        row.update(status="unstable", note=str(err).split(": ", 1)[-1].split(". Try")[0])
        res = None
    row["wall_simulate"] = time.perf_counter() - t0
    row["t_run"] = n_steps * dt
    if res is not None:
        d = res.diagnostics
        try:
            fit = measure_growth(d["t"], d["mode_amplitude"], d["kinetic_energy"])
        except (ValueError, FloatingPointError) as err:
            row.update(status="no fit", note=str(err))
        else:
            if not fit["growth_rate"] > 0.1 * theory:  # a flat or decaying "fit" is no growth
                row.update(status="no growth", note=f"fitted rate {fit['growth_rate']:.2g}")
            row.update(growth=fit["growth_rate"], growth_ke=fit["growth_rate_kinetic"],
                       window=fit["t_window"], residual=fit["residual"],
                       error=fit["growth_rate"] / theory - 1.0,
                       error_ke=fit["growth_rate_kinetic"] / theory - 1.0)
    # The compiled step is the same for every dt (dt is a traced parameter), so its cost is
    # measured once per (shape, particles); that also keeps load noise from ranking the dts.
    if (forces, shape, scale) not in step_costs:
        step_costs[forces, shape, scale] = step_cost(scene, plan["cost_steps"], plan["repeats"])
    row["step_s"] = step_costs[forces, shape, scale]
    row["cost"] = row["step_s"] / dt  # s per simulated time unit
    return row


def pareto(rows):
    """Mark rows no other fitted row beats in both |error| and cost."""
    ok = [r for r in rows if r["status"] == "ok"]
    for r in rows:
        r["front"] = r["status"] == "ok" and not any(
            (abs(o["error"]) <= abs(r["error"]) and o["cost"] <= r["cost"])
            and (abs(o["error"]) < abs(r["error"]) or o["cost"] < r["cost"]) for o in ok)


def label(r) -> str:
    forces = "" if r.get("forces", "brunel") == "brunel" else f"{r['forces']} "
    return f"{forces}{r['shape']} dt={r['dt']:g} {r['scale']}x"


def table(rows, markdown: bool):
    header = ["front", "forces", "shape", "dt", "particles", "status", "growth (mode)", "error",
              "growth (sqrt KE)", "error KE", "fit window", "cost ms / time unit",
              "simulate wall s"]
    body = []
    for r in rows:
        fitted = r["status"] == "ok"
        body.append([
            "*" if r["front"] else "", r.get("forces", "brunel"), r["shape"], f"{r['dt']:g}",
            f"{r['n_particles']:,} ({r['scale']}x)", r["status"],
            f"{r['growth']:.4f}" if fitted else "-", f"{100 * r['error']:+.1f}%" if fitted else "-",
            f"{r['growth_ke']:.4f}" if fitted else "-",
            f"{100 * r['error_ke']:+.1f}%" if fitted else "-",
            f"{r['window'][0]:.0f}-{r['window'][1]:.1f}" if fitted else "-",
            f"{1e3 * r['cost']:.1f}", f"{r['wall_simulate']:.1f}",
        ])
    widths = [max(len(x[i]) for x in [header] + body) for i in range(len(header))]
    if markdown:
        lines = [header, ["---"] * len(header)] + body
        return ["| " + " | ".join(c.ljust(w) for c, w in zip(x, widths)) + " |" for x in lines]
    lines = ["  ".join(c.ljust(w) for c, w in zip(x, widths)) for x in [header] + body]
    lines.insert(1, "-" * len(lines[0]))
    return lines


def recommend(rows, tol=(0.05, 0.10, 0.20)):
    ok = sorted((r for r in rows if r["status"] == "ok"), key=lambda r: r["cost"])
    out = []
    if not ok:
        return ["No setting produced a growth-rate fit."]
    best = min(ok, key=lambda r: abs(r["error"]))
    out.append(f"Closest to theory: {label(best)} ({100 * best['error']:+.1f}%, "
               f"{1e3 * best['cost']:.0f} ms per time unit) - for validation runs.")
    for t in tol:
        within = [r for r in ok if abs(r["error"]) <= t]
        if within:
            r = within[0]
            saving = ("also the closest" if r is best
                      else f"{best['cost'] / r['cost']:.1f}x cheaper than the closest")
            out.append(f"Cheapest within {100 * t:.0f}% of theory: {label(r)} "
                       f"({100 * r['error']:+.1f}%, {1e3 * r['cost']:.0f} ms per time unit, "
                       f"{saving}) - for sweeps and fits that need the rate to that accuracy.")
            break
    r = ok[0]
    out.append(f"Cheapest with a fit at all: {label(r)} ({100 * r['error']:+.1f}%, "
               f"{1e3 * r['cost']:.0f} ms per time unit) - for quick looks and debugging only.")
    bad = [label(r) + f" ({r['status']})" for r in rows if r["status"] != "ok"]
    if bad:
        out.append("Avoid: " + ", ".join(bad) + ".")
    return out


def describe_theory(rows) -> str:
    theories = sorted({round(r["theory"], 6) for r in rows})
    classical = all(r["theory_is_classical"] for r in rows)
    return ("theory = scene.theory['growth_rate'] = " + ", ".join(f"{t:.4f}" for t in theories)
            + (" (the classical sqrt(A g k))" if classical else ""))


def plot(rows, path: Path, theory_note: str):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(8.5, 6))
    markers = {"ngp": "s", "cic": "o", "tsc": "^"}
    ok = [r for r in rows if r["status"] == "ok"]
    errs = [max(abs(r["error"]), 1e-4) for r in ok]
    for r, e in zip(ok, errs):
        colour = "tab:red" if r["front"] else "0.45"
        ax.scatter(r["cost"], e, marker=markers[r["shape"]], s=70 if r["scale"] > 1 else 45,
                   facecolors=colour if r["scale"] > 1 else "none", edgecolors=colour,
                   linewidths=1.5, zorder=3)
        ax.annotate(label(r), (r["cost"], e), xytext=(5, 4) if r["scale"] == 1 else (5, -11),
                    textcoords="offset points",
                    fontsize=7.5, color=colour)
    front = sorted((r for r in ok if r["front"]), key=lambda r: r["cost"])
    if front:
        ax.plot([r["cost"] for r in front], [max(abs(r["error"]), 1e-4) for r in front],
                color="tab:red", lw=1.2, ls="--", zorder=2, label="Pareto front")
    failed = [r for r in rows if r["status"] != "ok"]
    if failed:
        top = 2.0 * max(errs) if errs else 1.0
        for r in failed:
            ax.scatter(r["cost"], top, marker="x", color="black", zorder=3)
            ax.annotate(f"{label(r)}: {r['status']}", (r["cost"], top),
                        xytext=(5, 4) if r["scale"] == 1 else (5, -11),
                        textcoords="offset points", fontsize=7)
        ax.axhline(top, color="0.8", lw=0.8, zorder=1)
    inc = incompressible_rows(path.parent)
    for r in inc:
        e = max(abs(r["error"]), 1e-4)
        errs.append(e)
        loose = r.get("tol", 1e-6) != 1e-6  # the float32-friendly tolerance: filled, label below
        ax.scatter(r["cost"], e, marker="D", s=45, facecolors="tab:blue" if loose else "none",
                   edgecolors="tab:blue", linewidths=1.5, zorder=3)
        name = f"{'SOR ' if r['solver'] == 'sor' else ''}dt={r['dt']:g}"
        ax.annotate(name, (r["cost"], e), xytext=(4, -11) if loose else (4, 5),
                    textcoords="offset points", fontsize=7.5, color="tab:blue")
    if inc:
        ax.scatter([], [], marker="D", facecolors="none", edgecolors="tab:blue",
                   label="incompressible θ-scheme, tol 1e-6\n(vs its own theory, 0.0477)")
        ax.scatter([], [], marker="D", facecolors="tab:blue", edgecolors="tab:blue",
                   label="incompressible, tol 1e-5")
    pairs = pair_rows(path.parent)
    for r in pairs:
        e = max(abs(r["error"]), 1e-4)
        errs.append(e)
        colour = "tab:green" if r["scheme"] == "incompressible" else "tab:purple"
        ax.scatter(r["wall"] / r["t_end"], e, marker="P", s=55, color=colour, zorder=3)
        ax.annotate(f"pair A={r['sr_amplitude']:g} dt={r['dt']:g}", (r["wall"] / r["t_end"], e),
                    xytext=(4, 5), textcoords="offset points", fontsize=7.5, color=colour)
    for scheme, colour in (("incompressible", "tab:green"), ("adiabatic", "tab:purple")):
        if any(r["scheme"] == scheme for r in pairs):
            load = max(r["load"] for r in pairs if r["scheme"] == scheme)
            ax.scatter([], [], marker="P", color=colour,
                       label=f"{scheme} with a pair law (soft, r_eq 0.7):\nwarm simulate wall / t, "
                             f"at load ≤ {load:.0f} (stiff_pairs.md)")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ys = errs + ([top] if failed else [])
    if ys:
        ax.set_ylim(min(ys) / 2.0, max(ys) * 2.0)
    ax.set_xlabel("cost: wall seconds per simulated time unit (compiled step, this machine)")
    ax.set_ylabel("|growth rate / theory - 1|  (m = 1)")
    ax.set_title("Rayleigh-Taylor m = 1: accuracy against cost\n" + theory_note, fontsize=10)
    for shape, m in markers.items():
        ax.scatter([], [], marker=m, facecolors="none", edgecolors="0.3", label=shape)
    ax.scatter([], [], marker="o", facecolors="none", edgecolors="0.3", label="paper's ppc")
    ax.scatter([], [], marker="o", facecolors="0.3", edgecolors="0.3", label="4x ppc")
    ax.legend(fontsize=8, loc="upper right")
    ax.grid(True, which="both", alpha=0.25)
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)


def incompressible_rows(out_dir: Path) -> list:
    """The incompressible θ-scheme's points, if ``benchmarks/incompressible.py`` has run (its
    adiabatic reference row is left out: the adiabatic points are this benchmark's own)."""
    path = out_dir / "incompressible.json"
    if not path.exists():
        return []
    return [r for r in json.loads(path.read_text()) if r["scheme"] == "incompressible"]


def pair_rows(out_dir: Path) -> list:
    """The 64 x 64 pair-law points of ``benchmarks/stiff_pairs.py``, if it has run (its cost is
    the warm ``simulate`` wall per simulated time, list rebuilds included; the figure's other
    points are a compiled step's); other grids are left out (this figure is the paper's 64²)."""
    path = out_dir / "stiff_pairs.json"
    if not path.exists():
        return []
    rows = json.loads(path.read_text())["rows"]
    return [r | {"t_end": r["n_steps"] * r["dt"]} for r in rows
            if r["grid"] == 64 and r["status"] == "ok"]


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--quick", action="store_true", help="tiny smoke run (well under 30 s)")
    parser.add_argument("--out-dir", type=Path, default=None, help="where the .md and .png go")
    parser.add_argument("--forces", nargs="+", default=["brunel"], choices=list(VARIANTS),
                        help="schemes to run (energy: cic and tsc at the paper's particles only; "
                             "energy-relaxed: the same with nu = 0.5, nu_order = 3; output "
                             "tradeoff_energy.* unless brunel is among them)")
    parser.add_argument("--replot", action="store_true",
                        help="redraw tradeoff.png from the tradeoff.json of an earlier run")
    args = parser.parse_args(argv)
    plan = QUICK if args.quick else FULL
    stem = "tradeoff" if "brunel" in args.forces else "tradeoff_energy"
    out_dir = args.out_dir or HERE / "results" / ("quick" if args.quick else "")
    out_dir.mkdir(parents=True, exist_ok=True)
    if args.replot:
        rows = json.loads((out_dir / f"{stem}.json").read_text())
        plot(rows, out_dir / f"{stem}.png", describe_theory(rows))
        print(f"redrew {out_dir / (stem + '.png')}")
        return

    t0, load0 = time.perf_counter(), os.getloadavg()[0]
    rows, step_costs = [], {}
    settings = [(f, scale, shape, dt) for f in args.forces for scale in plan["scales"]
                for shape in plan["shapes"] for dt in plan["dts"]
                if f == "brunel" or (shape != "ngp" and scale == 1)]  # energy: no NGP gradient
    for forces, scale, shape, dt in settings:
        print(f"  {forces} {shape} dt={dt:g} {scale}x ...", end=" ", flush=True)
        t1 = time.perf_counter()
        rows.append(run_one(shape, dt, scale, plan, step_costs, forces))
        r = rows[-1]
        print(f"{r['status']}"
              + (f", growth {r['growth']:.4f}" if r["status"] == "ok" else "")
              + f" ({time.perf_counter() - t1:.0f} s)", flush=True)
    pareto(rows)
    wall = time.perf_counter() - t0

    classical = all(r["theory_is_classical"] for r in rows)
    theory_note = describe_theory(rows)
    save_dts = sorted({round(r["save_dt"], 6) for r in rows})
    notes = [
        theory_note + "; error = measured / theory - 1.",
        f"runs to t = {plan['t_end']:g}; diagnostics every " + ", ".join(f"{s:g}" for s in save_dts)
        + " time units (every 0.5 where dt allows; dt = 0.2 saves every 2 steps = 0.4)."
        if not args.quick else f"--quick: runs to t = {plan['t_end']:g} only (fits are not meaningful).",
        "growth (mode) = measure_growth on the m = 1 harmonic of v_y, window chosen by the fit "
        "residual (<= 1%); growth (sqrt KE) over the same window (it mixes all modes).",
        f"cost = compiled step time / dt: the step time is the best of {plan['repeats']} warm "
        f"runs of a jitted {plan['cost_steps']}-step trajectory, measured once per shape and "
        "particle count (the step does not depend on dt; compile excluded). Step ms: "
        + ", ".join(f"{k[0]} {k[1]} {k[2]}x {1e3 * v:.2f}" for k, v in step_costs.items())
        + ". simulate wall = the whole "
        f"simulate() call (compile, diagnostics, NaN guard). Total benchmark {wall:.0f} s; "
        f"load average {load0:.1f} at start, {os.getloadavg()[0]:.1f} at end (shared cores).",
        "front * = Pareto front: no other fitted setting has both lower |error| and lower cost.",
    ]
    if classical:
        notes.append("With the classical theory the error also holds the physics the classical "
                     "rate leaves out (finite interface thickness, walls, compressibility lower "
                     "the m = 1 rate by some 13-15%): 'closest to theory' is not 'most accurate' "
                     "until the scene's exact linear rate is in place.")
    for r in rows:
        if r["note"]:
            notes.append(f"{label(r)}: {r['note']}")
    recs = recommend(rows)

    print()
    print("\n".join(table(rows, markdown=False)))
    print()
    print("\n".join(notes))
    print("\nRecommendation:")
    print("\n".join("  " + s for s in recs))

    md = (["# Speed/accuracy trade: Rayleigh-Taylor m = 1", "",
           "Generated by `python benchmarks/tradeoff.py" + (" --quick" if args.quick else "")
           + ("" if args.forces == ["brunel"] else " --forces " + " ".join(args.forces)) + "`.",
           "", f"![error against cost]({stem}.png)", ""]
          + table(rows, markdown=True) + ["", "## Notes", ""] + [f"- {n}" for n in notes]
          + ["", "## Recommendation", ""] + [f"- {s}" for s in recs] + [""]
          + ["## The incompressible θ-scheme", "",
             "Its points (blue diamonds in the figure) come from `benchmarks/incompressible.py`; "
             "the table is in [incompressible.md](incompressible.md).", ""])
    (out_dir / f"{stem}.md").write_text("\n".join(md))
    plot(rows, out_dir / f"{stem}.png", theory_note)
    raw = [{k: (v.item() if isinstance(v, np.generic) else v) for k, v in r.items()} for r in rows]
    (out_dir / f"{stem}.json").write_text(json.dumps(raw, indent=1, allow_nan=True))
    print(f"\nwrote {out_dir / (stem + '.md')}, {stem}.png and {stem}.json")


if __name__ == "__main__":
    main()
