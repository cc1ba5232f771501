"""The pair period's time-step limit, measured: ω τ at which a pair force's leapfrog goes unstable.

ω is ``jaxpic.scenes._short_range.pair_frequency`` (the spectral radius of the pair force's
Jacobian at the start, by power iteration), τ = dt / sr_substeps the kick interval. Each run is
forced past ``jaxpic.stability``'s refusal and records whether it stayed finite and its energy
error max|E − E_0| / KE_0:

the small warm crystal (``poly``, pure pair dynamics, T = 0.01, float64) for 2000 steps, the
energy error as a fraction of its kinetic energy at the start.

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
from jaxpic.scenes import crystal  # noqa: E402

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


def main():
    warnings.simplefilter("ignore")
    rows = []
    base = crystal(nx=4, ny=6, n_rows=6, temperature=0.01, dtype="float64", force=True)
    w = base.settings["pair_frequency"]
    for target in TARGETS:
        t0 = time.time()
        scene = crystal(nx=4, ny=6, n_rows=6, temperature=0.01, dtype="float64", dt=target / w, force=True)
        ok, err = run(scene, 2000)
        rows.append(dict(case="crystal, poly", dt=target / w, omega=scene.settings["pair_frequency"],
                         omega_tau=scene.settings["pair_step"], finite=ok, energy_error=err,
                         wall=time.time() - t0))
        print(rows[-1], flush=True)
    OUT.mkdir(exist_ok=True)
    (OUT / "pair_limit.json").write_text(json.dumps(rows, indent=1))
    lines = ["# The pair period's time-step limit (`benchmarks/pair_limit.py`)", "",
             "ω: spectral radius of the pair force's Jacobian at the start (power iteration); "
             "τ = dt / sr_substeps. Energy error: max|E − E_0| / KE_0 over the run.", "",
             "| case | dt | ω | ω τ | finite | energy error |", "|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['case']} | {r['dt']:.4g} | {r['omega']:.3g} | "
                     f"{r['omega_tau']:.2f} | {'yes' if r['finite'] else '**no**'} | {r['energy_error']:.3g} |")
    (OUT / "pair_limit.md").write_text("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
