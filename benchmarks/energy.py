"""Energy books of the paper's scheme (forces=brunel) and the energy-conserving one (forces=energy).

For each scheme and particle shape (NGP, CIC, TSC; the energy scheme has no NGP: its weights are
piecewise constant, so −∂E/∂x vanishes), the paper's Rayleigh–Taylor scene (64 × 64, m = 1,
float64) runs to t = 40 at dt = 0.1 (and the energy scheme's TSC also at dt = 0.05, to show
the Δt² law, and with the order-3 ν-relaxation that its Rayleigh–Taylor growth needs), and a randomly loaded uniform gas (32 × 32, 9 per cell, float64) to t = 20. Each
scheme's books are its own diagnostics: the paper's with the half-step kinetic energy it has
always reported, the energy scheme's with the synchronous v^n (``jaxpic.schemes.energy.books``).
Reported: |ΔE|/ΔKE at t = 20 and 40 (the issue's "130 %" is the paper's at t = 40), and the cost
per particle-step of each compiled step on the RT scene in float32 (best of 3 interleaved rounds
of 3 warm runs of a 40-step trajectory each).

Run: ``python benchmarks/energy.py`` (≈5 minutes on 2 shared CPU cores). Writes
``benchmarks/results/energy.md``, ``energy.png`` and ``energy.json``.
"""

from __future__ import annotations

import json
import os
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
# (forces, shape, dt, ν, nu_order): the last case is the energy scheme as the README recommends
# it for Rayleigh–Taylor, with order-3 relaxation (its books count the dissipation).
CASES = [("brunel", "ngp", 0.1, 0.0, 1), ("brunel", "cic", 0.1, 0.0, 1), ("brunel", "tsc", 0.1, 0.0, 1),
         ("energy", "cic", 0.1, 0.0, 1), ("energy", "tsc", 0.1, 0.0, 1), ("energy", "tsc", 0.05, 0.0, 1),
         ("energy", "tsc", 0.1, 0.5, 3)]


def name(forces, shape, nu, order) -> str:
    return f"{forces} {shape}" + (f" ν={nu:g} n={order}" if nu else "")


def series(scene, t_end, save_dt=0.5):
    import jax

    import jaxpic
    from jaxpic.diagnostics import diagnose

    dt = float(scene.params.dt)
    se = max(1, round(save_dt / dt))
    n = se * round(t_end / dt / se)
    run = jax.jit(jaxpic.trajectory(jaxpic.make_step(scene.config), n, save_every=se,
                                    post_process=lambda s, p: diagnose(scene.config, p, s, scene.mode)))
    _, d = run(scene.state, scene.params)
    d0 = diagnose(scene.config, scene.params, scene.state, scene.mode)
    out = {k: np.concatenate([[float(d0[k])], np.asarray(v, float)]).tolist()
           for k, v in d.items() if k in ("t", "kinetic_energy", "total_energy", "mode_amplitude",
                                          "relaxation_dissipation")}
    out["conserved"] = (np.asarray(out["total_energy"])  # E + what ν-relaxation removed
                        + np.asarray(out.get("relaxation_dissipation", 0.0))).tolist()
    return out


def step_costs(cases, rounds=3, repeats=3, n_steps=40):
    """ns per particle-step of each compiled step on the RT scene (float32), measured in
    interleaved rounds (best of all) so that the shared cores' load hits every scheme alike."""
    import jax

    import jaxpic
    from jaxpic.scenes import rayleigh_taylor

    runs = {}
    for key in cases:
        scene = rayleigh_taylor(forces=key[0], shape=key[1], nu=key[2], nu_order=key[3])
        run = jax.jit(jaxpic.trajectory(jaxpic.make_step(scene.config), n_steps))
        jax.block_until_ready(run(scene.state, scene.params))
        runs[key] = (run, scene)
    best = dict.fromkeys(cases, float("inf"))
    for _ in range(rounds):
        for key, (run, scene) in runs.items():
            for _ in range(repeats):
                t0 = time.perf_counter()
                jax.block_until_ready(run(scene.state, scene.params))
                best[key] = min(best[key], time.perf_counter() - t0)
    return {k: v / n_steps / runs[k][1].state.x.shape[0] * 1e9 for k, v in best.items()}


def ratio_at(d, t):
    """ΔE/ΔKE at ``t``; with ν-relaxation the kinetic energy made is ΔKE + what it removed."""
    t_arr = np.asarray(d["t"])
    i = int(np.argmin(np.abs(t_arr - t)))
    e, ke = np.asarray(d["conserved"]), np.asarray(d["kinetic_energy"])
    made = ke[i] - ke[0] + np.asarray(d.get("relaxation_dissipation", np.zeros_like(ke)))[i]
    return (e[i] - e[0]) / made


def main():
    import jax

    from jaxpic.scenes import rayleigh_taylor, uniform_gas

    t_start, load0 = time.perf_counter(), os.getloadavg()[0]
    # float32 first: x64 is switched on by the float64 scenes
    costs = step_costs(list(dict.fromkeys((f, s, nu, n) for f, s, _, nu, n in CASES)))
    for key, c in costs.items():
        print(f"cost {name(*key)}: {c:.0f} ns/particle/step", flush=True)
    jax.config.update("jax_enable_x64", True)
    rows = []
    for forces, shape, dt, nu, order in CASES:
        t0 = time.perf_counter()
        knobs = dict(forces=forces, shape=shape, dt=dt, dtype="float64", nu=nu, nu_order=order)
        rt = series(rayleigh_taylor(**knobs), 40.0)
        gas = series(uniform_gas(nx=32, ny=32, load="random", **knobs), 20.0)
        rows.append(dict(forces=forces, shape=shape, dt=dt, nu=nu, nu_order=order, rt=rt, gas=gas,
                         rt_20=ratio_at(rt, 20), rt_40=ratio_at(rt, 40), gas_20=ratio_at(gas, 20),
                         dissipated_40=rt.get("relaxation_dissipation", [0.0])[-1]
                         / (rt["kinetic_energy"][-1] - rt["kinetic_energy"][0]),
                         cost_ns=costs[forces, shape, nu, order]))
        print(f"{name(forces, shape, nu, order)} dt={dt}: RT |dE|/dKE t=20 {rows[-1]['rt_20']:+.3g}, t=40 "
              f"{rows[-1]['rt_40']:+.3g}; gas {rows[-1]['gas_20']:+.3g} "
              f"({time.perf_counter() - t0:.0f} s)", flush=True)
    out = HERE / "results"
    out.mkdir(exist_ok=True)
    (out / "energy.json").write_text(json.dumps(rows))
    plot(rows, out / "energy.png")
    cic_ratio = costs["energy", "cic", 0.0, 1] / costs["brunel", "cic", 0.0, 1]
    tsc_ratio = costs["energy", "tsc", 0.0, 1] / costs["brunel", "tsc", 0.0, 1]
    relaxed_ratio = costs["energy", "tsc", 0.5, 3] / costs["brunel", "tsc", 0.0, 1]
    lines = ["# Energy books: the paper's scheme against forces=energy", "",
             "Generated by `python benchmarks/energy.py`.", "", "![energy error](energy.png)", "",
             "| forces | shape | dt | RT ΔE/ΔKE at t = 20 | RT ΔE/ΔKE at t = 40 | noisy gas ΔE/ΔKE at t = 20 | RT dissipated / ΔKE at t = 40 | ns / particle / step (RT, float32) |",
             "|---|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['forces']}{' ν = %g, n = %d' % (r['nu'], r['nu_order']) if r['nu'] else ''} "
                     f"| {r['shape']} | {r['dt']:g} | {100 * r['rt_20']:+.3g} % | "
                     f"{100 * r['rt_40']:+.3g} % | {100 * r['gas_20']:+.3g} % | "
                     f"{100 * r['dissipated_40']:.3g} % | {r['cost_ns']:.0f} |")
    lines += ["", "## Notes", "",
              "- ΔE = total_energy(t) − total_energy(0) from each scheme's own diagnostics; ΔKE "
              "likewise. The paper's scheme reports the half-step kinetic energy ½Σ|v^{n−1/2}|²; "
              "the energy scheme the synchronous ½Σ|v^n|² of its leapfrog invariant.",
              "- With ν-relaxation ΔE is that of total_energy + relaxation_dissipation, the "
              "quantity the scheme conserves, and ΔKE counts the kinetic energy made, ΔKE + "
              "dissipated; 'dissipated / ΔKE' is what the relaxation removed, over ΔKE alone.",
              "- The energy scheme has no NGP (its gradient vanishes; refused).",
              f"- Cost, energy / paper: CIC {cic_ratio:.2f}x, TSC {tsc_ratio:.2f}x (target 1.5x); "
              f"TSC with order-3 relaxation {relaxed_ratio:.2f}x (three more deposit–gathers).",
              f"- Total {time.perf_counter() - t_start:.0f} s; load average {load0:.1f} at start, "
              f"{os.getloadavg()[0]:.1f} at end: the 2 CPU cores were shared with other sessions.",
              ""]
    (out / "energy.md").write_text("\n".join(lines))
    print("\n".join(lines))


def plot(rows, path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(12, 4.6), constrained_layout=True)
    colours = {"ngp": "C2", "cic": "C0", "tsc": "C3"}
    for ax, key, title in ((axes[0], "rt", "Rayleigh–Taylor (64x64, m = 1)"),
                           (axes[1], "gas", "noisy uniform gas (32x32, 9 per cell)")):
        for r in rows:
            d = r[key]
            t, e = np.asarray(d["t"]), np.asarray(d["conserved"])
            err = np.maximum(np.abs(e - e[0]), 1e-12)
            style = "-" if r["forces"] == "energy" else "--"
            ax.semilogy(t[1:], err[1:], style, color="C1" if r["nu"] else colours[r["shape"]],
                        lw=2.2 if r["dt"] == 0.05 else 1.3, alpha=0.6 if r["dt"] == 0.05 else 1.0,
                        label=f"{name(r['forces'], r['shape'], r['nu'], r['nu_order'])} dt={r['dt']:g}")
        plain = [r for r in rows if r["forces"] == "energy" and not r["nu"]][-1]
        ke = np.asarray(plain[key]["kinetic_energy"])
        ax.semilogy(np.asarray(plain[key]["t"])[1:], np.abs(ke - ke[0])[1:], ":", color="0.4",
                    label="ΔKE (energy tsc)")
        ax.set_xlabel("t")
        ax.set_ylabel("|E(t) − E(0)|")
        ax.set_title(title)
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=7.5)
    fig.suptitle("energy error of each scheme's own books (with ν: E + dissipated): dashed = paper's "
                 "(brunel), solid = forces=energy")
    fig.savefig(path, dpi=120)
    plt.close(fig)


if __name__ == "__main__":
    main()
