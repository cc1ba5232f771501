"""The capillary wave's frequency against theory, and where its error comes from.

The capillary-wave scene (σ = 5, g = 0, heavy 12.3 below light 3, y_size 2, m = 1 on 32 x 32,
dt = 0.1, float64) is run for two periods in variants that each change one thing from the
defaults (diffuse-mode seed, ν = 0.02, amplitude 0.02, compensated CSF filter), plus a control
without CSF: an interfacial *gravity* wave of the same frequency (σ = 0, g = σk²/|[ρ]|), which
measures the scheme's own error on the same wave. Signal: v_y cos(kx) weighted to the interface
by exp(−((y − y_int)/2y_size)²), every 10 steps; fitted by one damped cosine
(``jaxpic.diagnostics.fit_damped_cosine``); the error is against the compressible theory of the
scene (``theory.surface_tension.capillary_wave_compressible``). Also, with no particles: the
linear response of the discrete CSF force to the diffuse mode displaced on the exact grid
density, over that of the linearised force (ω² ∝ σ, so its square root is the ω factor).

Written to ``benchmarks/results/capillary_wave.{md,json,png}``; ``--quick`` runs 300 steps into
``benchmarks/results/quick/``.
"""

from __future__ import annotations

import argparse
import json
import math
import pathlib
import time

import jax

jax.config.update("jax_enable_x64", True)
import jax.numpy as jnp  # noqa: E402
import numpy as np  # noqa: E402

import jaxpic  # noqa: E402
from jaxpic.diagnostics import fit_damped_cosine  # noqa: E402
from jaxpic.forces.csf import csf_force  # noqa: E402
from jaxpic.scenes import capillary_wave  # noqa: E402
from jaxpic.theory import surface_tension as st_theory  # noqa: E402

K = 2 * math.pi / 32
G_SAME = 5.0 * K * K / 9.3  # the gravity whose wave has the capillary wave's frequency

VARIANTS = {
    "default": {},
    "binomial filter": dict(csf_filter="binomial"),
    "paper seed (eqs. 24-25)": dict(seed="paper"),
    "nu = 0.01": dict(nu=0.01),
    "nu = 0.04": dict(nu=0.04),
    "nu = 0": dict(nu=0.0),
    "gravity wave, no CSF (control)": dict(sigma=0.0, g=G_SAME),
}


def run(kw, n_steps):
    scene = capillary_wave(dtype="float64", **kw)
    st = scene.settings
    yi, ys = st["y_int"], st["y_size"]

    def signal(s, p):
        w = jnp.exp(-(((s.x[:, 1] - yi) / (2 * ys)) ** 2))
        return s.t, jnp.mean(s.v[:, 1] * jnp.cos(K * s.x[:, 0]) * w)

    t0 = time.perf_counter()
    _, (t, y) = jax.jit(jaxpic.trajectory(jaxpic.make_step(scene.config), n_steps, save_every=10,
                                          post_process=signal))(scene.state, scene.params)
    t, y = np.asarray(t), np.asarray(y)
    om_c = scene.theory["frequency_compressible"]
    fit = fit_damped_cosine(t, y, om_c)
    return dict(settings={k: v for k, v in kw.items()}, omega_theory=scene.theory["frequency"],
                omega_compressible=om_c, omega_fit=fit["frequency"], residual=fit["residual"],
                damping=fit["damping"], error=fit["frequency"] / om_c - 1,
                error_incompressible=fit["frequency"] / scene.theory["frequency"] - 1,
                seconds=time.perf_counter() - t0), (t, y / y[0], om_c)


def grid_response(csf_filter, xi0=0.05):
    """Discrete CSF force of the displaced diffuse mode over the linearised one, projected on
    the mode (exact grid density, no particles)."""
    scene = capillary_wave(dtype="float64", csf_filter=csf_filter)
    st, grid = scene.settings, scene.config.grid
    prof = jaxpic.theory.TanhProfile(st["rho1"], st["rho2"], st["y_int"], st["y_size"])
    wave = st_theory.capillary_wave(K, st["sigma"], st["rho1"], st["rho2"], st["y_int"],
                                    st["y_size"], grid.ly)
    y = np.arange(grid.ny + 1.0)
    xi = np.interp(y, wave.y, wave.xi_y)
    x = np.arange(grid.nx)[:, None]
    mode = np.cos(K * x) * xi[None]
    flat = prof.rho(y)[None] * np.ones((grid.nx, 1))
    shifted = prof.rho(y[None] - xi0 * mode)
    force = lambda r: np.asarray(csf_force(scene.config.csf, scene.params.csf, jnp.asarray(r)))[1]  # noqa: E731
    discrete = np.sum((force(shifted) - force(flat)) * mode)
    # linearised CSF (jaxpic.theory.surface_tension): F_y = σ k² ξ_y ρ'/|[ρ]| for level sets
    # y = y0 + ξ_y cos kx; heavy below (ρ' < 0) it pulls a crest down
    jump = abs(st["rho2"] - st["rho1"])
    linear = np.sum(st["sigma"] * K * K * xi0 * mode**2 * np.gradient(prof.rho(y))[None] / jump)
    r = float(discrete / linear)
    return dict(response=r, omega_factor=math.sqrt(r),
                filter=math.cos(K / 2) ** 8 * ((1 + 4 * math.sin(K / 2) ** 2) if csf_filter == "compensated" else 1))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true")
    args = ap.parse_args()
    n_steps = 300 if args.quick else 2900
    out = pathlib.Path(__file__).parent / "results" / ("quick" if args.quick else "")
    out.mkdir(parents=True, exist_ok=True)
    runs, series = {}, {}
    for name, kw in VARIANTS.items():
        runs[name], series[name] = run(kw, n_steps)
        print(f"{name:32s} error {runs[name]['error']:+.2%}  residual {runs[name]['residual']:.3f}", flush=True)
    response = {f: grid_response(f) for f in ("binomial", "compensated")}
    (out / "capillary_wave.json").write_text(json.dumps(dict(runs=runs, response=response), indent=1))

    lines = ["# Capillary wave: frequency against theory", "",
             f"Two periods ({n_steps} steps of dt = 0.1), float64, CPU (2 cores shared with other "
             "work: times are not benchmarks). Error of the fitted ω against the compressible "
             "theory of each scene (and the incompressible one); rms misfit of one damped cosine "
             "over its amplitude (> 0.05: the wave is lost in noise, the fit means nothing).", "",
             "| variant | ω theory (compr.) | ω fitted | error | error vs incompr. | misfit |",
             "|---|---|---|---|---|---|"]
    for name, r in runs.items():
        lines.append(f"| {name} | {r['omega_compressible']:.5f} | {r['omega_fit']:.5f} | "
                     f"{r['error']:+.2%} | {r['error_incompressible']:+.2%} | {r['residual']:.3f} |")
    lines += ["", "Linear response of the discrete CSF force on the exact grid density (no particles), "
              "m = 1, 4 smoothing passes:", "", "| filter | response | ω factor | filter formula |",
              "|---|---|---|---|"]
    for f, r in response.items():
        lines.append(f"| {f} | {r['response']:.4f} | {r['omega_factor']:.4f} | {r['filter']:.4f} |")
    (out / "capillary_wave.md").write_text("\n".join(lines) + "\n")

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(8, 4))
    for name in ("default", "binomial filter", "nu = 0"):
        t, y, om = series[name]
        ax.plot(t, y, label=f"{name} ({runs[name]['error']:+.1%})" if name != "nu = 0" else name)
    ax.plot(t, np.cos(om * t), "k--", lw=1, label="theory cos(ωt), compressible")
    ax.set_ylim(-1.5, 1.5)
    ax.set_xlabel("t (Δ/c_s)")
    ax.set_ylabel("interface v_y (normalised)")
    ax.set_title("capillary wave, σ = 5, m = 1, 32 × 32")
    ax.legend(fontsize=8, loc="lower left")
    fig.tight_layout()
    fig.savefig(out / "capillary_wave.png", dpi=110)


if __name__ == "__main__":
    main()
