"""The pair period's time-step limit, measured: ω τ at which a pair force's leapfrog goes unstable,
and how far the cheap bound that screens the check lies above ω.

ω is ``jaxpic.scenes._short_range.pair_frequency`` (the spectral radius of the pair force's
Jacobian at the start, by power iteration), τ = dt / sr_substeps the kick interval. Each run is
forced past ``jaxpic.stability``'s refusal and records whether it stayed finite and its energy
error max|E − E_0| / KE_0:

the small warm crystal (``poly``, pure pair dynamics, T = 0.01, float64) for 2000 steps, the
energy error as a fraction of its kinetic energy at the start.

The second table: ω_G (``pair_frequency_bound``, the block-Gershgorin bound of one pass over the
pairs) against ω on the crystal, drop and Rayleigh–Taylor scenes of the tests, both couplings.
The scene check computes ω only where ω_G τ is past the warning, so the limit stays in units of
ω.

``python benchmarks/pair_limit.py`` writes ``benchmarks/results/pair_limit.{md,json}``.
"""

from __future__ import annotations

import json
import pathlib
import time
import warnings

import jax
import numpy as np

jax.config.update("jax_enable_x64", True)

import jaxpic  # noqa: E402
from jaxpic.scenes import crystal, liquid_drop, rayleigh_taylor  # noqa: E402
from jaxpic.scenes._short_range import pair_frequency, pair_frequency_bound  # noqa: E402

OUT = pathlib.Path(__file__).parent / "results"
TARGETS = (1.0, 1.25, 1.5, 1.65, 1.8, 2.1)


def run(scene, steps):
    try:
        res = jaxpic.simulate(scene, steps, save_every=10, progress=False)
    except jaxpic.NonFiniteError:
        return False, float("nan")
    d = res.diagnostics
    e = d["total_energy"]
    ok = bool(np.all(np.isfinite(e)))
    return ok, float(np.max(np.abs(e - e[0])) / max(d["kinetic_energy"][0], 1e-300))


RT = dict(nx=16, ny=16, y_int=8.0, y_size=2.0, rho1=2.0, rho2=6.0, pm_top=6.0, dtype="float64")
BOUND_CASES = {
    "crystal (poly, T = 0, 8 x 8)": lambda: crystal(dtype="float64"),
    "crystal (poly, T = 0.01, 4 x 6)": lambda: crystal(nx=4, ny=6, n_rows=6, temperature=0.01,
                                                       dtype="float64"),
    "crystal (lj, T = 0)": lambda: crystal(dtype="float64", short_range="lj"),
    "liquid drop (poly)": lambda: liquid_drop(dtype="float64"),
    "RT 16 x 16, soft r_eq 0.7, direct": lambda: rayleigh_taylor(**RT, short_range="soft", r_eq=0.7,
                                                                 sr_coupling="direct", dt=0.1),
    "RT 16 x 16, soft r_eq 0.7, grid": lambda: rayleigh_taylor(**RT, short_range="soft", r_eq=0.7,
                                                               sr_coupling="grid", dt=0.1),
    "RT 16 x 16, eq. 26, direct": lambda: rayleigh_taylor(**RT, short_range="paper",
                                                          sr_coupling="direct", dt=0.05),
    "RT 16 x 16, eq. 26, grid": lambda: rayleigh_taylor(**RT, short_range="paper", dt=0.05),
    "RT 16 x 16, poly, direct": lambda: rayleigh_taylor(**RT, short_range="poly",
                                                        sr_coupling="direct", dt=0.05),
}


def omegas(scene):
    c, p, s = scene.config, scene.params, scene.state
    return pair_frequency(c, p, s.x, s.species), pair_frequency_bound(c, p, s.x, s.species)


def main():
    warnings.simplefilter("ignore")
    bounds = []
    for case, build in BOUND_CASES.items():
        w, wg = omegas(build())
        bounds.append(dict(case=case, omega=w, omega_bound=wg, ratio=wg / w))
        print(bounds[-1], flush=True)
    rows = []
    base = crystal(nx=4, ny=6, n_rows=6, temperature=0.01, dtype="float64", force=True)
    w = omegas(base)[0]
    for target in TARGETS:
        t0 = time.time()
        scene = crystal(nx=4, ny=6, n_rows=6, temperature=0.01, dtype="float64", dt=target / w, force=True)
        ok, err = run(scene, 2000)
        rows.append(dict(case="crystal, poly", dt=target / w, omega=scene.settings["pair_frequency"],
                         omega_tau=scene.settings["pair_step"], finite=ok, energy_error=err,
                         wall=time.time() - t0))
        print(rows[-1], flush=True)
    OUT.mkdir(exist_ok=True)
    (OUT / "pair_limit.json").write_text(json.dumps({"limit": rows, "bound": bounds}, indent=1))
    lines = ["# The pair period's time-step limit (`benchmarks/pair_limit.py`)", "",
             "ω: spectral radius of the pair force's Jacobian at the start (power iteration); "
             "τ = dt / sr_substeps. Energy error: max|E − E_0| / KE_0 over the run.", "",
             "| case | dt | ω | ω τ | finite | energy error |", "|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['case']} | {r['dt']:.4g} | {r['omega']:.3g} | "
                     f"{r['omega_tau']:.2f} | {'yes' if r['finite'] else '**no**'} | {r['energy_error']:.3g} |")
    lines += ["", "ω_G: the block-Gershgorin bound max_p(‖Σ_q K_pq‖ + Σ_q ‖K_pq‖) "
              "(`pair_frequency_bound`); ω: the power iteration.", "",
              "| scene | ω | ω_G | ω_G / ω |", "|---|---|---|---|"]
    for b in bounds:
        lines.append(f"| {b['case']} | {b['omega']:.4g} | {b['omega_bound']:.4g} | {b['ratio']:.3f} |")
    (OUT / "pair_limit.md").write_text("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
