"""The pair liquid's self-heating: what drives it, and the pressure filter that stops it (issue 16).

The liquid start's runs heat once the thermostat is off (docs/sweeps-and-fits.md #liquid-start:
T ×3 by t ≈ 30 at g = 0.1). This separates the causes on quiet-hex's scene (32 × 32, ρ 4.6188 |
10.392, y_int 16, y_size 0.5, hex loader, pm_top 6, float64; the law cubic r_eq 1.0, A 0.05,
χ 2, direct coupling; the liquid start melted 10 units with draw 0, seed amplitude 0), by the
kinetic temperature T = ½⟨|v − v̄|²⟩ per fluid (v̄ each fluid's mean) after the melt, thermostat
off, every unit of time:

* ``HEAT``: at g = 10⁻⁶ (no RT drive; the melt also at that g) for 90 units: the law with TSC and
  CIC, each with ``pressure_filter`` "none" (the paper's) and "compensated"; the law at dt/2; χ = 0
  (no labels); and the pair force switched almost off (A 10⁻⁹: a thermal gas on the same grid).
  T = 10⁻⁴ and 3·10⁻⁴.
* ``RT``: the scene's own g = 0.1 for 30 units, TSC, filter none and compensated (T = 3·10⁻⁴).
* ``WHERE``: in the unfiltered TSC run at T = 10⁻⁴ at t = 70, the kinetic energy in the grid's
  fluid velocity gathered back (P v) against the rest ((1 − P) v, particle scale), and the
  x-spectrum of the deposited momentum.
* ``COST``: what the filter does to long waves: the cold grid-only runs of the same scene (no
  pair force, the loaded hex step, seed 10⁻³ by eqs. 24–25, TSC), m = 1–4, the late rate (a line
  through ln|a| over t = 20–35, a = |Σ v_y e^{ikx}|/N, ``sigma0_filter``'s window) with and
  without the filter.

Units: cells Δ, c_s, Δ/c_s; T in c_s² per component.

Usage: ``python benchmarks/liquid_heating.py [--quick]``; writes
``benchmarks/results/liquid_heating.{md,json,png}`` (``--quick``: 20 units, T = 3·10⁻⁴, TSC only, to
``results/quick/``). On one core each 90-unit run took about 40 s (build and melt included).
"""

from __future__ import annotations

import argparse
import json
import os
import time

import jax

jax.config.update("jax_enable_x64", True)

import jax.numpy as jnp  # noqa: E402
import numpy as np  # noqa: E402

import jaxpic  # noqa: E402
from jaxpic.forces.pressure import PARITY  # noqa: E402
from jaxpic.interp import deposit, gather, stencil  # noqa: E402
from jaxpic.scenes import _liquid  # noqa: E402
from jaxpic.scenes.rayleigh_taylor import rayleigh_taylor  # noqa: E402

SCENE = dict(nx=32, ny=32, y_int=16, y_size=0.5, rho1=4.6188, rho2=10.3923, pm_top=6, g=0.1,
             dtype="float64", loader="hex", shape="tsc", dt=0.05)
LAW = dict(short_range="cubic", r_eq=1.0, sr_amplitude=0.05, sr_coupling="direct", sr_cross=2.0,
           sr_start="liquid", sr_temperature=3e-4, sr_melt_time=10, sr_melt_seed=0, mode=3, amplitude=0.0)
G0 = 1e-6  # no RT drive (the scene's theory needs g > 0)
HEAT = {  # name: knobs over SCENE + LAW + g = G0
    "tsc": {}, "tsc, filtered": {"pressure_filter": "compensated"},
    "cic": {"shape": "cic"}, "cic, filtered": {"shape": "cic", "pressure_filter": "compensated"},
    "tsc, dt/2": {"dt": 0.025}, "tsc, χ = 0": {"sr_cross": 0.0},
    "tsc, gas (A 1e-9)": {"sr_amplitude": 1e-9},
}
RT = {"tsc": {}, "tsc, filtered": {"pressure_filter": "compensated"}}
COST_MODES = (1, 2, 3, 4)
LATE = (20.0, 35.0)
RESULTS = os.path.join(os.path.dirname(__file__), "results")


def temperatures(knobs, t_end):
    """``(t, T_light, T_heavy)`` every unit of time from the start of ``rayleigh_taylor(**knobs)``
    (thermostat off), the snapshots (one a unit), and the scene."""
    scene = rayleigh_taylor(**knobs)
    dt = float(scene.params.dt)
    every = int(round(1.0 / dt))
    n = int(round(t_end / dt)) // every * every
    res = jaxpic.simulate(scene, n, save_every=every, snapshot_every=every, progress=False)
    fluid = jnp.asarray(loaded_fluid(knobs), jnp.int32)
    rows = [(s["t"], *np.asarray(_liquid.kinetic_temperature(jnp.asarray(s["velocities"]), fluid, 2)))
            for s in res.snapshots]
    return np.asarray(rows, np.float64), res.snapshots, scene


def loaded_fluid(knobs):
    """Each particle's fluid (1 heavy), from where it was loaded: the same scene unmelted
    (``sr_melt_time`` 0 keeps the loaded positions; the particles keep their order)."""
    loaded = rayleigh_taylor(**{**knobs, "sr_melt_time": 0.0})
    return np.asarray(loaded.state.x)[:, 1] > knobs["y_int"]


def where(scene, snap):
    """Kinetic energy of P v (the fluid velocity gathered back) and of (1 − P) v, and the share of
    each x-mode m = 0 … nx/2 in the deposited momentum's power (interior rows)."""
    cfg = scene.scheme
    x, v = jnp.asarray(snap["positions"]), jnp.asarray(snap["velocities"])
    st = stencil(cfg.grid, x, cfg.shape)
    rho = deposit(cfg.grid, st)
    mom = deposit(cfg.grid, st, v)
    vf = mom / jnp.maximum(rho, 1e-12)[None]
    pv = np.asarray(gather(st, vf, PARITY))
    v = np.asarray(v)
    power = np.sum(np.abs(np.fft.rfft(np.asarray(mom)[:, :, 2:-2], axis=1)) ** 2, axis=(0, 2))
    return {"ke_fluid": 0.5 * float(np.sum(pv**2)), "ke_particle_scale": 0.5 * float(np.sum((v - pv) ** 2)),
            "x_power_share": (power / power.sum()).tolist()}


def late_rate(scene, t_end=LATE[1]):
    dt = float(scene.params.dt)
    n = int(round(t_end / dt)) // 10 * 10
    res = jaxpic.simulate(scene, n, save_every=10, progress=False)
    t = np.asarray(res.diagnostics["t"])
    a = np.abs(np.asarray(res.diagnostics["mode_amplitude"]))
    sel = (t >= LATE[0] - 1e-9) & (t <= LATE[1] + 1e-9)
    return float(np.polyfit(t[sel], np.log(a[sel]), 1)[0])


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true")
    args = ap.parse_args()
    out_dir = os.path.join(RESULTS, "quick") if args.quick else RESULTS
    os.makedirs(out_dir, exist_ok=True)
    t_heat, temps = (20.0, (3e-4,)) if args.quick else (90.0, (1e-4, 3e-4))
    heat_cases = {k: HEAT[k] for k in (("tsc", "tsc, filtered") if args.quick else HEAT)}
    res = {"heat": {}, "rt": {}, "cost": {}, "where": None}
    for T in temps:
        for name, over in heat_cases.items():
            t0 = time.time()
            knobs = {**SCENE, **LAW, "g": G0, "sr_temperature": T, **over}
            rows, snaps, scene = temperatures(knobs, t_heat)
            res["heat"][f"{name} | T {T:g}"] = {"T": T, "rows": rows.tolist()}
            print(f"heat {name:>18} T {T:g}: light ×{rows[-1, 1] / T:.2f}, heavy ×{rows[-1, 2] / T:.2f}"
                  f" at t {rows[-1, 0]:.0f} ({time.time() - t0:.0f} s)", flush=True)
            if name == "tsc" and T == temps[0] and not args.quick:
                snap = min(snaps, key=lambda q: abs(q["t"] - 70.0))
                res["where"] = {"t": snap["t"], **where(scene, snap)}
    for name, over in RT.items():
        rows = temperatures({**SCENE, **LAW, **over}, 20.0 if args.quick else 30.0)[0]
        res["rt"][name] = {"rows": rows.tolist()}
        print(f"rt {name}: light ×{rows[-1, 1] / 3e-4:.2f}, heavy ×{rows[-1, 2] / 3e-4:.2f}", flush=True)
    for m in (COST_MODES[1:2] if args.quick else COST_MODES):
        for filt in ("none", "compensated"):
            scene = rayleigh_taylor(**{**SCENE, "mode": m, "amplitude": 1e-3, "pressure_filter": filt})
            res["cost"][f"m {m} | {filt}"] = {"m": m, "filter": filt, "rate": late_rate(scene),
                                               "theory": float(scene.theory["growth_rate"])}
        c = res["cost"]
        print(f"cost m {m}: {c[f'm {m} | none']['rate']:.5f} -> {c[f'm {m} | compensated']['rate']:.5f}", flush=True)
    with open(os.path.join(out_dir, "liquid_heating.json"), "w") as f:
        json.dump(res, f, indent=1)
    write_md(res, os.path.join(out_dir, "liquid_heating.md"))
    plot(res, os.path.join(out_dir, "liquid_heating.png"))


def write_md(res, path):
    lines = ["# The pair liquid's self-heating (benchmarks/liquid_heating.py)", "",
             "T after the melt, thermostat off, as a multiple of the melt's T (light | heavy fluid), "
             f"at g = {G0:g}:", "",
             "| case | T | t = 10 | 30 | 50 | 70 | 90 |", "|---|---|---|---|---|---|---|"]
    for key, r in res["heat"].items():
        rows = np.asarray(r["rows"])
        cells = []
        for t in (10, 30, 50, 70, 90):
            i = np.flatnonzero(np.abs(rows[:, 0] - t) < 1e-6)
            cells.append(f"{rows[i[0], 1] / r['T']:.2f} \\| {rows[i[0], 2] / r['T']:.2f}" if len(i) else "")
        lines.append(f"| {key.split(' | ')[0]} | {r['T']:g} | " + " | ".join(cells) + " |")
    lines += ["", "At the scene's g = 0.1 (T = 3e-4), the same multiple:", "",
              "| case | t = 10 | 20 | 30 |", "|---|---|---|---|"]
    for key, r in res["rt"].items():
        rows = np.asarray(r["rows"])
        cells = []
        for t in (10, 20, 30):
            i = np.flatnonzero(np.abs(rows[:, 0] - t) < 1e-6)
            cells.append(f"{rows[i[0], 1] / 3e-4:.2f} \\| {rows[i[0], 2] / 3e-4:.2f}" if len(i) else "")
        lines.append(f"| {key} | " + " | ".join(cells) + " |")
    if res["where"]:
        w = res["where"]
        share = np.asarray(w["x_power_share"])
        top = np.argsort(share[1:])[::-1][:3] + 1
        lines += ["", f"Unfiltered TSC, T = 1e-4, at t = {w['t']:.0f}: kinetic energy {w['ke_fluid']:.3g} in "
                  f"P v (the grid's fluid velocity), {w['ke_particle_scale']:.3g} at the particle scale; "
                  "the largest x-modes of the deposited momentum (m ≥ 1): "
                  + ", ".join(f"m = {m} ({share[m]:.3f})" for m in top) + f"; m = 0 {share[0]:.3f}."]
    lines += ["", f"Cold grid-only runs, late rate over t = {LATE[0]:g}–{LATE[1]:g}, the filter's cost:", "",
              "| m | none | compensated | ratio | theory (unfiltered scene) |", "|---|---|---|---|---|"]
    for m in sorted({r["m"] for r in res["cost"].values()}):
        a, b = res["cost"][f"m {m} | none"], res["cost"][f"m {m} | compensated"]
        lines.append(f"| {m} | {a['rate']:.5f} | {b['rate']:.5f} | {b['rate'] / a['rate']:.4f} | {a['theory']:.5f} |")
    with open(path, "w") as f:
        f.write("\n".join(lines) + "\n")


def plot(res, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, 2, figsize=(11, 4))
    names = list(dict.fromkeys(k.split(" | ")[0] for k in res["heat"]))
    temps = sorted({r["T"] for r in res["heat"].values()})
    for key, r in res["heat"].items():
        rows = np.asarray(r["rows"])
        name = key.split(" | ")[0]
        axes[0].semilogy(rows[:, 0], rows[:, 2] / r["T"], color=f"C{names.index(name)}",
                         ls=("-", ":")[temps.index(r["T"])], label=f"{name}, T {r['T']:g}")
    axes[0].set(xlabel="t (Δ/c_s)", ylabel="T_heavy / T_melt", title=f"g = {G0:g}")
    axes[0].legend(fontsize=6)
    for key, r in res["rt"].items():
        rows = np.asarray(r["rows"])
        for j, fl in ((1, "light"), (2, "heavy")):
            axes[1].semilogy(rows[:, 0], rows[:, j] / 3e-4, label=f"{key}, {fl}", ls="--" if "filtered" in key else "-")
    axes[1].set(xlabel="t (Δ/c_s)", ylabel="T / T_melt", title="g = 0.1")
    axes[1].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)


if __name__ == "__main__":
    main()
