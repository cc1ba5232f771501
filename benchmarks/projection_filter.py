"""The θ-scheme's projection filter: the resolved buoyancy it keeps against the hourglass modes it holds.

The incompressible scheme smooths the density of its projection (step 4) by (1, 2, 1) passes in
x and y, because the projection cannot see the grid's hourglass modes and a grid-scale density
drives them (``jaxpic.schemes.incompressible.smooth``). The x-passes also take cos^{2s}(k/2)
off a mode k's buoyancy: the scheme's Rayleigh–Taylor rates fall below theory as the wavelength
shortens (docs/incompressible.md). ``projection_filter="compensated"`` follows the s passes by
one pass of (−s/4, 1 + s/2, −s/4) in x, whose 1 + s sin²(k/2) cancels the k² term, so the mode
keeps its buoyancy to O(k⁴) while the grid scale still goes to 0.

For each filter (``projection_smoothing`` s, ``projection_filter``) this measures

* the growth rate against the incompressible theory of the scene:
  32 × 32, ρ 2 / 6, ``n_row`` 128 (a quiet, commensurate start), seed 0.01, m = 2 and 3
  (λ = 16 and 10.7 cells); and the paper's 64 × 64 scene, m = 1 and 2 (λ = 64, 32); float64,
  Δt = 0.5, to t = 100, rate from ``measure_growth``;
* the hourglass drive: the 32 × 32 layout with gravity reversed (stable), at rest, positions
  jittered by ±0.1 cell (a grid-scale density), 300 steps of Δt = 0.5: the largest kinetic
  energy and particle speed reached (0 for a scheme that holds every mode).

Run: ``python benchmarks/projection_filter.py`` (about 6 min at load 11 on 2 cores; ``--quick``: a smoke test).
Writes ``benchmarks/results/projection_filter.{md,json}``.
"""

from __future__ import annotations

import json
import os
import time
import warnings
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
FILTERS = [(2, "binomial"), (0, "binomial"), (2, "compensated"), (3, "compensated"), (4, "compensated")]
SMALL = dict(nx=32, ny=32, y_int=16.0, rho1=2.0, rho2=6.0, n_row=128)
RT_CASES = [("32², m = 2", SMALL, 2), ("32², m = 3", SMALL, 3), ("64² (paper), m = 1", {}, 1),
            ("64² (paper), m = 2", {}, 2)]


def rt_rate(scene_kw, mode, s, filt, n_steps=200):
    import jaxpic
    from jaxpic.diagnostics import NoLinearPhase, measure_growth
    from jaxpic.scenes import rayleigh_taylor

    sc = rayleigh_taylor(scheme="incompressible", dtype="float64", dt=0.5, amplitude=0.01, mode=mode,
                         projection_smoothing=s, projection_filter=filt, **scene_kw)
    d = jaxpic.simulate(sc, n_steps, save_every=2, progress=False).diagnostics
    theory = sc.theory["growth_rate"]
    try:
        g = measure_growth(d["t"], d["mode_amplitude"], d["kinetic_energy"])
    except NoLinearPhase as err:
        return dict(rate=None, theory=theory, error=None, note=str(err))
    return dict(rate=g["growth_rate"], theory=theory, error=g["growth_rate"] / theory - 1,
                window=list(g["t_window"]))


def hourglass(s, filt, n_steps=300):
    import dataclasses

    import jax
    import jax.numpy as jnp

    import jaxpic
    from jaxpic.scenes import rayleigh_taylor

    sc = rayleigh_taylor(scheme="incompressible", dtype="float64", dt=0.5, g=-0.05, amplitude=0.0,
                         projection_smoothing=s, projection_filter=filt, **{**SMALL, "n_row": None})
    jitter = jax.random.uniform(jax.random.PRNGKey(1), sc.state.x.shape, jnp.float64) - 0.5
    x = sc.state.x + 0.2 * jitter
    x = x.at[:, 0].set(jnp.mod(x[:, 0], 32.0)).at[:, 1].set(jnp.clip(x[:, 1], 0.01, 31.99))
    sc = dataclasses.replace(sc, state=dataclasses.replace(sc.state, x=x))
    r = jaxpic.simulate(sc, n_steps, save_every=10, progress=False)
    return dict(ke_max=float(np.max(r.diagnostics["kinetic_energy"])),
                v_max=float(np.max(np.abs(np.asarray(r.state.v)))))


def main(argv=None):
    import argparse

    import jax

    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--quick", action="store_true", help="two filters, 32² m = 2 only, 40 steps "
                        "(a smoke test; writes to results/quick/)")
    args = parser.parse_args(argv)
    filters = [FILTERS[0], FILTERS[-1]] if args.quick else FILTERS
    cases = RT_CASES[:1] if args.quick else RT_CASES
    rt_steps, rest_steps = (40, 40) if args.quick else (200, 300)

    jax.config.update("jax_enable_x64", True)
    warnings.simplefilter("ignore")  # the short-mode warnings name what this measures
    rows = []
    for s, filt in filters:
        t0 = time.perf_counter()
        row = dict(smoothing=s, filter=filt,
                   rt={name: rt_rate(kw, m, s, filt, rt_steps) for name, kw, m in cases},
                   hourglass=hourglass(s, filt, rest_steps))
        row["wall"] = time.perf_counter() - t0
        rows.append(row)
        print(s, filt, {k: (None if v["error"] is None else round(100 * v["error"], 2)) for k, v in row["rt"].items()},
              row["hourglass"], f"{row['wall']:.0f} s", flush=True)
    load = os.getloadavg()
    head = ["| s | filter | " + " | ".join(n for n, _, _ in cases) + " | hourglass KE max | max speed |",
            "|---|---|" + "---|" * (len(cases) + 2)]
    lines = []
    for r in rows:
        cells = []
        for name, _, _ in cases:
            v = r["rt"][name]
            cells.append("no phase" if v["error"] is None else f"{100 * v['error']:+.1f} %")
        lines.append(f"| {r['smoothing']} | {r['filter']} | " + " | ".join(cells)
                     + f" | {r['hourglass']['ke_max']:.3g} | {r['hourglass']['v_max']:.3f} |")
    md = ["# The θ-scheme's projection filter (`benchmarks/projection_filter.py`)", "",
          "Growth rate against the incompressible theory (float64, Δt = 0.5, seed 0.01, to t = 100; "
          "32²: ρ 2 / 6, `n_row` 128; 64²: the paper's scene) and the hourglass drive (32², gravity "
          "reversed, at rest, positions jittered ±0.1 cell, 300 steps: largest KE and particle speed), "
          "for `projection_smoothing` s and `projection_filter`. s = 2, binomial is the default; "
          f"s = 0 is the paper's. Load average at the end {load[0]:.1f} (2 cores).", ""] + head + lines + [""]
    out = HERE / "results" / ("quick" if args.quick else "")
    out.mkdir(parents=True, exist_ok=True)
    (out / "projection_filter.md").write_text("\n".join(md))
    (out / "projection_filter.json").write_text(json.dumps(rows, indent=1))
    print("\n".join(head + lines))


if __name__ == "__main__":
    main()
