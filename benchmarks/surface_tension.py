"""CSF surface tension: curvature error and parasitic currents against resolution and smoothing.

Two measurements, written to ``benchmarks/results/surface_tension.{md,json,png}``:

1. **Curvature error** of ``jaxpic.forces.csf.curvature`` on the rim of a drop of radius R
   (tanh width 1), for the density given on the nodes exactly ("grid") and as deposited from the
   laplace-drop scene's particles ("particles"), R = 6, 8, 12, 16 cells, 0–4 smoothing passes:
   the |∇ρ|-weighted mean and rms of κ r − 1 (r the node's own radius: a diffuse rim has
   κ = 1/r on each level set, not 1/R).
2. **Parasitic currents and the Laplace jump** of the laplace-drop scene (σ = 1, ν = 0.1,
   float64) run to t = 50: the largest rms particle speed over the run as a fraction of the
   capillary velocity (σ/⟨ρ⟩R)^{1/2}, and the total-pressure jump averaged over t = 25–50,
   divided by σ/R.

``--quick`` runs a tiny version into ``benchmarks/results/quick/``.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import pathlib
import time

import jax

jax.config.update("jax_enable_x64", True)
import jax.numpy as jnp  # noqa: E402
import numpy as np  # noqa: E402

import jaxpic  # noqa: E402
from jaxpic.forces.csf import curvature  # noqa: E402
from jaxpic.interp import deposit, stencil  # noqa: E402
from jaxpic.scenes import laplace_drop  # noqa: E402


def box(radius):
    n = int(4 * radius + 16)
    return n + n % 2


def curvature_errors(radii, passes):
    rows = []
    for R in radii:
        n = box(R)
        scene = laplace_drop(nx=n, ny=n, radius=float(R), width=1.0, sigma=1.0, dtype="float64")
        grid = scene.config.grid
        x, y = (np.asarray(c) for c in grid.node_coordinates())
        r = np.hypot(x - n / 2, y - n / 2)
        exact = 4.0 + 4.0 * (1 - np.tanh(r - R))
        dep = np.asarray(deposit(grid, stencil(grid, scene.state.x, scene.config.shape)))
        for source, rho in (("grid", exact), ("particles", dep)):
            w = np.hypot(*np.gradient(exact))  # weight by the true rim
            for s in passes:
                e = np.asarray(curvature(jnp.asarray(rho), s)) * r - 1.0
                rows.append(dict(radius=R, source=source, smoothing=s,
                                 mean=float((e * w).sum() / w.sum()),
                                 rms=float(np.sqrt((e**2 * w).sum() / w.sum()))))
    return rows


def total_jump(scene, state, r_in, r_out):
    grid = scene.config.grid
    rho = np.asarray(deposit(grid, stencil(grid, state.x, scene.config.shape)))
    p = float(scene.params.p0) * (rho / float(scene.params.rho0)) ** float(scene.params.gamma)
    total = p + np.asarray(state.b[0]) ** 2 / (8 * math.pi)
    x, y = (np.asarray(c) for c in grid.node_coordinates())
    r = np.hypot(x - grid.lx / 2, y - grid.ly / 2)
    return total[r < r_in].mean() - total[(r > r_out) & (r < r_out + 4)].mean()


def parasitic(radii, passes, t_end):
    rows = []
    for R in radii:
        for s in passes:
            n = box(R)
            scene = laplace_drop(nx=n, ny=n, radius=float(R), width=1.0, sigma=1.0, nu=0.1,
                                 csf_smoothing=s, dtype="float64")
            chunk = 100
            run = jax.jit(jaxpic.trajectory(jaxpic.make_step(scene.config), chunk, save_every=chunk,
                                            post_process=lambda st, p: jnp.sqrt(2 * jnp.mean(st.v**2))))
            state, speeds, jumps = scene.state, [], []
            t0 = time.perf_counter()
            for _ in range(int(round(t_end / float(scene.params.dt))) // chunk):
                state, v = run(state, scene.params)
                speeds.append(float(v[-1]))
                jumps.append(total_jump(scene, state, R - 4.0, R + 4.0))
            uc = scene.theory["capillary_velocity"]
            rows.append(dict(radius=R, smoothing=s, max_rms_speed=max(speeds) / uc,
                             final_rms_speed=speeds[-1] / uc,
                             jump=float(np.mean(jumps[len(jumps) // 2:])) / scene.theory["pressure_jump"],
                             wall_s=time.perf_counter() - t0))
            print(rows[-1], flush=True)
    return rows


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true")
    args = ap.parse_args()
    out = pathlib.Path(__file__).parent / "results" / ("quick" if args.quick else "")
    out.mkdir(parents=True, exist_ok=True)
    radii = (6, 8) if args.quick else (6, 8, 12, 16)
    passes = (0, 4) if args.quick else (0, 1, 2, 4)
    curv = curvature_errors(radii, passes)
    par = parasitic((8,) if args.quick else (6, 8, 12), (1, 4) if args.quick else (1, 2, 4),
                    5.0 if args.quick else 50.0)
    load = os.getloadavg()
    (out / "surface_tension.json").write_text(json.dumps(dict(curvature=curv, parasitic=par,
                                                              loadavg=load), indent=1))
    lines = ["# CSF surface tension: curvature error and parasitic currents", "",
             f"float64, CPU (2 cores shared with other jobs; load average {load[0]:.1f}).", "",
             "## Curvature error κr − 1 on the rim (|∇ρ|-weighted), width 1", "",
             "| R | density | smoothing | mean | rms |", "|---|---|---|---|---|"]
    lines += [f"| {c['radius']} | {c['source']} | {c['smoothing']} | {c['mean']:+.3f} | {c['rms']:.3f} |"
              for c in curv]
    lines += ["", "## Laplace drop, σ = 1, ν = 0.1, to t = 50", "",
              "| R | smoothing | max rms speed / U_σ | final / U_σ | jump / (σ/R) |",
              "|---|---|---|---|---|"]
    lines += [f"| {p['radius']} | {p['smoothing']} | {p['max_rms_speed']:.4f} | "
              f"{p['final_rms_speed']:.4f} | {p['jump']:.4f} |" for p in par]
    (out / "surface_tension.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(1, 3, figsize=(13, 3.8))
    for source, ls in (("grid", "--"), ("particles", "-")):
        for s in passes:
            sel = [c for c in curv if c["source"] == source and c["smoothing"] == s]
            ax[0].plot([c["radius"] for c in sel], [c["rms"] for c in sel], ls, marker="o",
                       label=f"{source}, {s} passes")
    ax[0].set(xlabel="R (cells)", ylabel="rms of κr − 1 on the rim", yscale="log",
              title="curvature error")
    ax[0].legend(fontsize=7)
    for s in sorted({p["smoothing"] for p in par}):
        sel = [p for p in par if p["smoothing"] == s]
        ax[1].plot([p["radius"] for p in sel], [p["max_rms_speed"] for p in sel], marker="o",
                   label=f"{s} passes")
        ax[2].plot([p["radius"] for p in sel], [p["jump"] for p in sel], marker="o",
                   label=f"{s} passes")
    ax[1].set(xlabel="R (cells)", ylabel="max rms speed / (σ/⟨ρ⟩R)^½", yscale="log",
              title="parasitic currents, t ≤ 50")
    ax[2].axhline(1.0, color="k", lw=0.8)
    ax[2].axhspan(0.97, 1.03, color="0.9")
    ax[2].set(xlabel="R (cells)", ylabel="(P_in − P_out) / (σ/R)", title="Laplace jump")
    for a in ax[1:]:
        a.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out / "surface_tension.png", dpi=120)


if __name__ == "__main__":
    main()
