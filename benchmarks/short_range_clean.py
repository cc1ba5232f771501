"""A clean Rayleigh–Taylor run with the short-range force on: the purely repulsive ``soft`` law.

The study (``short_range_study.py``) finds that every cohesive law tried has a spinodal band
crossing the scene's 3 → 12.3 profile, so its fluids clump and the growth is not RT's. A law
without attraction has no band: ``soft`` (U = ε(1 − r/r_eq)², the DPD conservative force) adds a
pressure P_sr ≈ ρ²επr_eq²/12 that rises with ρ everywhere. This script runs the RT scene to
t = 100 (the whole linear phase) without and with it and fits the m = 1 growth rate with
``measure_growth``, against the no-force theory of the same profile:

* ``soft``, direct coupling, balanced start (B_z also carries the row-mean pair force);
* ``soft``, the paper's grid coupling, balanced start;
* ``soft``, direct coupling, the paper's start;

plus the law's lattice equation of state over the scene's density range.

Usage: ``python benchmarks/short_range_clean.py [--full] [--replot]`` (default 32 x 32 cells at the paper's
densities; ``--full``: the paper's 64 x 64). Writes ``benchmarks/results/short_range_clean.{json,md,png}``.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import pathlib
import time

import jax
import jax.numpy as jnp
import numpy as np

import jaxpic
from jaxpic.diagnostics import measure_growth
from jaxpic.forces import short_range as sr
from jaxpic.scenes import rayleigh_taylor

OUT = pathlib.Path(__file__).parent / "results"
R_EQ = math.sqrt(2.0 / 12.3)
DT, T_END = 0.1, 100.0


def soft_eos():
    """Virial pressure of ``soft`` on the hexagonal and square lattices, ρ = 1 … 14."""
    from short_range_study import virial_pressure

    p = sr.make_short_range_params(jnp.float64, r_eq=R_EQ)
    rhos = np.linspace(1.0, 14.0, 131)
    out = {"rho": rhos.tolist()}
    for kind in ("square", "hex"):
        P = np.array([virial_pressure("soft", p, r, kind) for r in rhos])
        out[kind] = {"P_sr": P.tolist(), "min_dP_drho": float(np.gradient(P, rhos).min())}
    out["mean_field"] = (rhos**2 * float(sr.well_depth(p)) * math.pi * R_EQ**2 / 12).tolist()
    return out


def run(label, size, **kw):
    scene = rayleigh_taylor(**size, dt=DT, **kw)
    n = int(round(T_END / DT))
    t0 = time.time()
    res = jaxpic.simulate(scene, n, save_every=5, progress=False)
    wall = time.time() - t0
    d = res.diagnostics
    fit = measure_growth(d["t"], d["mode_amplitude"], d["kinetic_energy"])
    theory = scene.theory["growth_rate"]
    row = {"label": label, "settings": kw, "n_particles": int(scene.state.x.shape[0]),
           "growth_rate": fit["growth_rate"], "theory": theory,
           "error": fit["growth_rate"] / theory - 1.0, "window": list(fit["t_window"]),
           "t": d["t"].tolist(), "kinetic_energy": d["kinetic_energy"].tolist(),
           "mode_amplitude": d["mode_amplitude"].tolist(),
           "rebuilds_per_step": float(d["neighbor_rebuilds"][-1]) / n if "neighbor_rebuilds" in d else None,
           "reallocations": len(res.reallocations), "wall_s": wall}
    print(f"{label:40s} γ = {row['growth_rate']:.4f} ({100 * row['error']:+.1f} % of {theory:.4f}), "
          f"window {row['window'][0]:.0f}–{row['window'][1]:.0f}, wall {wall:.0f} s", flush=True)
    return row


def figure(rows, eos, path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(1, 2, figsize=(12, 4.2), constrained_layout=True)
    for i, r in enumerate(rows):
        t, a = np.array(r["t"]), np.array(r["mode_amplitude"])
        ax[0].semilogy(t, a, color=f"C{i}", label=f"{r['label']}: γ {100 * r['error']:+.1f} %")
    t = np.array(rows[0]["t"])
    i30 = int(np.argmin(np.abs(t - 30.0)))  # the theory's slope through the no-force run at t = 30
    a30 = rows[0]["mode_amplitude"][i30]
    ax[0].semilogy(t, a30 * np.exp(rows[0]["theory"] * (t - t[i30])), "k:",
                   label=f"theory γ = {rows[0]['theory']:.4f}")
    ax[0].set_ylim(rows[0]["mode_amplitude"][0] / 3, 3 * max(max(r["mode_amplitude"]) for r in rows))
    ax[0].set_xlabel("t [Δ/c_s]")
    ax[0].set_ylabel("m = 1 mode amplitude")
    ax[0].set_title("Rayleigh–Taylor with the repulsive 'soft' law (A = 1, r_eq = 0.403)")
    ax[0].legend(fontsize=7)
    rho = np.array(eos["rho"])
    for kind, style in (("square", "--"), ("hex", "-")):
        ax[1].plot(rho, eos[kind]["P_sr"], style, label=f"virial, {kind} lattice")
    ax[1].plot(rho, eos["mean_field"], "k:", label="mean field ρ²επr_eq²/12")
    ax[1].axvspan(3, 12.3, color="0.92", zorder=-1)
    ax[1].set_xlabel("ρ [particles per cell]")
    ax[1].set_ylabel("P_sr")
    ax[1].set_title("its equation of state: dP/dρ ≥ 0, no spinodal")
    ax[1].legend(fontsize=7)
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--full", action="store_true", help="the paper's 64 x 64 (default 32 x 32)")
    ap.add_argument("--replot", action="store_true", help="redraw the figure from the saved JSON")
    args = ap.parse_args()
    OUT.mkdir(exist_ok=True)
    if args.replot:
        saved = json.loads((OUT / "short_range_clean.json").read_text())
        return figure(saved["runs"], saved["eos"], OUT / "short_range_clean.png")
    size = {} if args.full else dict(nx=32, ny=32, y_int=16.0)
    soft = dict(short_range="soft", sr_amplitude=1.0, r_eq=R_EQ)
    rows = [run("no force", size),
            run("soft, direct, balanced start", size, **soft, sr_coupling="direct", sr_start="balanced"),
            run("soft, grid, balanced start", size, **soft, sr_coupling="grid", sr_start="balanced"),
            run("soft, direct, paper's start", size, **soft, sr_coupling="direct")]
    jax.config.update("jax_enable_x64", True)
    eos = soft_eos()
    (OUT / "short_range_clean.json").write_text(json.dumps({"runs": rows, "eos": eos}, indent=1))
    figure(rows, eos, OUT / "short_range_clean.png")
    grid = "64 x 64" if args.full else "32 x 32"
    lines = ["# A clean RT run with the short-range force on (the 'soft' law)", "",
             f"Generated by `python benchmarks/short_range_clean.py{' --full' if args.full else ''}` "
             f"({grid}, float32, dt = {DT}, t = 0–{T_END:g}; {os.cpu_count()} CPU cores, load average "
             f"{os.getloadavg()[0]:.1f} at the end).", "",
             "| run | growth rate | theory | error | fit window | list rebuilds / step | reallocations | wall s |",
             "| --- | --- | --- | --- | --- | --- | --- | --- |"]
    for r in rows:
        rb = "—" if r["rebuilds_per_step"] is None else f"{r['rebuilds_per_step']:.2f}"
        lines.append(f"| {r['label']} | {r['growth_rate']:.4f} | {r['theory']:.4f} | {100 * r['error']:+.1f} % | "
                     f"{r['window'][0]:.0f}–{r['window'][1]:.0f} | {rb} | {r['reallocations']} | {r['wall_s']:.0f} |")
    lines += ["", f"Smallest dP_sr/dρ over ρ = 1–14: square lattice {eos['square']['min_dP_drho']:.3f}, "
              f"hexagonal {eos['hex']['min_dP_drho']:.3f} (≥ 0: no spinodal)."]
    (OUT / "short_range_clean.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
