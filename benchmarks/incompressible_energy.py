"""Where did the paper's incompressible code lose its kinetic energy? KE + PE against time.

The paper (§IV): "a code based on this algorithm lost a substantial part of its kinetic energy
in a 500 timestep run ... even with short-range forces switched off"; the authors suspected
their SOR. This runs the paper's Rayleigh–Taylor problem (64 x 64, m = 1, seed 0.1, float32,
dt = 0.25) for 2000 steps under the θ-scheme, once per variant:

* the solver: SOR at tolerances 1e-2 … 1e-6 (ω = 1.9, at most 300 sweeps), and CG (1e-6);
* the particle update: pure FLIP (eq. 18, ν = 0), PIC-blended (ν = 0.05) and pure PIC (ν = 1);
* θ = 1 against the paper's 1/2;
* the position push of eq. 20 with the particle velocity instead of the grid's;
* the projection's density unsmoothed (smooth = 0, the paper's) instead of two (1,2,1) passes;
* U^{n−θ} carried on the grid instead of deposited from the particles.

For each, the energy error ΔE = (KE + PE)(t) − (KE + PE)(0) is reported at step 500 and 2000,
relative to the kinetic energy then (a loss of "a substantial part of its kinetic energy" is
ΔE/KE ≈ −0.3 or worse), with the solver's mean iterations and largest residual.

Run: ``python benchmarks/incompressible_energy.py`` (≈15 min on 2 shared cores); ``--quick`` for 200 steps.
Writes ``benchmarks/results/incompressible_energy.{md,json,png}``.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent

BASE = dict(solver="cg", tol=1e-6)
VARIANTS = [
    ("CG 1e-6 (default)", {}, {}),
    ("SOR 1e-2", dict(solver="sor", tol=1e-2, max_iter=300), {}),
    ("SOR 1e-3", dict(solver="sor", tol=1e-3, max_iter=300), {}),
    ("SOR 1e-4", dict(solver="sor", tol=1e-4, max_iter=300), {}),
    ("SOR 1e-6", dict(solver="sor", tol=1e-6, max_iter=300), {}),
    ("PIC blend nu=0.05", dict(nu=0.05), {}),
    ("pure PIC nu=1", dict(nu=1.0), {}),
    ("theta=1", dict(theta=1.0), {}),
    ("push with U_p", {}, dict(push="particle")),
    ("no density smoothing", {}, dict(smooth=0)),
    ("paper-like: SOR 1e-3, U_p push, no smoothing", dict(solver="sor", tol=1e-3, max_iter=300),
     dict(push="particle", smooth=0)),
    ("U carried on the grid", dict(grid_velocity="carried"), {}),
]


def run_variant(name, scene_kw, config_kw, n_steps, dt):
    from jaxpic.scenes import rayleigh_taylor
    from jaxpic.simulate import NonFiniteError, simulate

    scene = rayleigh_taylor(scheme="incompressible", dt=dt, **{**BASE, **scene_kw})
    if config_kw:
        scene = dataclasses.replace(scene, scheme=dataclasses.replace(scene.scheme, **config_kw))
    t0 = time.perf_counter()
    try:
        d = simulate(scene, n_steps, save_every=10, chunk=500, progress=False).diagnostics
        status = "ok"
    except NonFiniteError as err:
        return dict(name=name, status=f"non-finite: {err}", wall=time.perf_counter() - t0)
    e = d["total_energy"] - d["total_energy"][0]
    out = dict(name=name, status=status, wall=time.perf_counter() - t0, t=d["t"].tolist(),
               dE=e.tolist(), ke=d["kinetic_energy"].tolist(),
               iterations=float(np.mean(d["solver_iterations"][1:])),
               max_residual=float(np.max(d["solver_residual"])))
    for step in (500, n_steps):
        i = min(step // 10, len(e) - 1)
        out[f"dE_{step}"] = float(e[i])
        out[f"rel_{step}"] = float(e[i] / d["kinetic_energy"][i])
    return out


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--quick", action="store_true")
    parser.add_argument("--replot", action="store_true", help="redraw incompressible_energy.png from its json")
    args = parser.parse_args(argv)
    n_steps, dt = (200, 0.25) if args.quick else (2000, 0.25)
    out_dir = HERE / "results" / ("quick" if args.quick else "")
    out_dir.mkdir(parents=True, exist_ok=True)
    if args.replot:
        plot(json.loads((out_dir / "incompressible_energy.json").read_text()), out_dir / "incompressible_energy.png")
        return
    rows = []
    for name, skw, ckw in VARIANTS:
        print(f"  {name} ...", end=" ", flush=True)
        rows.append(run_variant(name, skw, ckw, n_steps, dt))
        r = rows[-1]
        print(r["status"] if r["status"] != "ok" else
              f"dE/KE = {r['rel_500']:+.3f} at 500, {r[f'rel_{n_steps}']:+.3f} at {n_steps} "
              f"({r['wall']:.0f} s)", flush=True)
    head = (f"| variant | ΔE/KE at 500 | ΔE/KE at {n_steps} | ΔE at 500 | ΔE at {n_steps} | "
            "solver iterations (mean) | max residual |")
    lines = [head, "|" + " --- |" * 7]
    for r in rows:
        if r["status"] != "ok":
            lines.append(f"| {r['name']} | {r['status']} | | | | | |")
            continue
        lines.append(f"| {r['name']} | {r['rel_500']:+.3f} | {r[f'rel_{n_steps}']:+.3f} | "
                     f"{r['dE_500']:+.1f} | {r[f'dE_{n_steps}']:+.1f} | {r['iterations']:.1f} | "
                     f"{r['max_residual']:.1e} |")
    md = ["# Energy of the incompressible θ-scheme: where the paper's loss came from", "",
          f"Generated by `python benchmarks/incompressible_energy.py{' --quick' if args.quick else ''}`: the "
          f"paper's RT run (64 x 64, m = 1, seed 0.1, float32), dt = {dt}, {n_steps} steps; "
          "ΔE = (KE + PE)(t) − (KE + PE)(0), KE at the same time. 2 CPU cores shared with "
          "other jobs (walls are not benchmarks).", "", "![energy](incompressible_energy.png)", ""] + lines + [""]
    (out_dir / "incompressible_energy.md").write_text("\n".join(md))
    (out_dir / "incompressible_energy.json").write_text(json.dumps(rows, indent=1))
    plot(rows, out_dir / "incompressible_energy.png")
    print("\n".join(lines))


def plot(rows, path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (a, b) = plt.subplots(1, 2, figsize=(13, 5))
    colours = plt.cm.tab20(np.linspace(0, 1, 20))
    for i, r in enumerate(rows):
        if r["status"] != "ok":
            continue
        t, de, ke = np.asarray(r["t"]), np.asarray(r["dE"]), np.asarray(r["ke"])
        style = dict(color=colours[(2 * i) % 20 + (i >= 10)], lw=2.2 if i == 0 else 1.2,
                     ls="--" if r["name"].startswith("SOR") else "-", label=r["name"])
        a.plot(t, de, **style)
        b.plot(t, de / np.maximum(ke, 1e-30), **style)
    a.set_xlabel("t")
    a.set_ylabel("Δ(KE + PE)")
    a.set_yscale("symlog", linthresh=1.0)
    a.set_ylim(-1e5, 1e4)
    b.set_xlabel("t")
    b.set_ylabel("Δ(KE + PE) / KE")
    b.set_ylim(-1.5, 0.5)
    for ax in (a, b):
        ax.axvline(125, color="0.7", ls=":", lw=1)
        ax.grid(alpha=0.3)
    b.legend(fontsize=7)
    fig.suptitle("Incompressible θ-scheme, paper's RT run, dt = 0.25 (dotted: step 500)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


if __name__ == "__main__":
    main()
