"""The trade of ``sr_substeps``, measured: a stiff pair law on Rayleigh–Taylor (adiabatic scheme,
grid forces on) at a larger dt with the pair force sub-cycled n times, against a small dt.

16 x 16 RT (ρ 2 / 6, float64), the purely repulsive ``soft`` law at r_eq = 0.7 coupled
directly, amplitude A = 10 and 100 (ω = 3.6 √A by power iteration: 11 and 36); dt = 0.05, 0.1,
0.2, 0.5 and n = 1, 4, 16, each run to t = 5. Each point records what ``jaxpic.stability``
says (a refusal is recorded, not forced: the pair limit ω dt/n ≤ 1.5 is what n lifts, the
Courant limit of the grid forces is not), the energy error max|E − E_0| per particle (c_s²) and
the wall time per unit simulated time of a second, compiled run.

``python benchmarks/substeps.py`` writes ``benchmarks/results/substeps.{md,json}``.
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
from jaxpic.scenes import rayleigh_taylor  # noqa: E402
from jaxpic.stability import LimitError  # noqa: E402

OUT = pathlib.Path(__file__).parent / "results"
RT = dict(nx=16, ny=16, y_int=8.0, y_size=2.0, rho1=2.0, rho2=6.0, pm_top=6.0, dtype="float64",
          short_range="soft", r_eq=0.7, sr_coupling="direct")
AMPLITUDES = (10.0, 100.0)
DTS = (0.05, 0.1, 0.2, 0.5)
SUBSTEPS = (1, 4, 16)
T_END = 5.0


def point(amplitude, dt, n):
    row = dict(sr_amplitude=amplitude, dt=dt, sr_substeps=n)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            scene = rayleigh_taylor(**RT, sr_amplitude=amplitude, dt=dt, sr_substeps=n)
    except LimitError as err:
        what = "pair period" if "pair" in str(err).split(">")[0] else "Courant / grid"
        return row | dict(status=f"refused ({what})")
    steps = round(T_END / dt)
    row |= dict(omega_tau=scene.settings.get("pair_step"), steps=steps)
    try:
        every = max(1, steps // 10)
        jaxpic.simulate(scene, steps, save_every=every, progress=False)  # compile
        t0 = time.perf_counter()
        res = jaxpic.simulate(scene, steps, save_every=every, progress=False)
        wall = time.perf_counter() - t0
    except jaxpic.NonFiniteError:
        return row | dict(status="non-finite")
    e = res.diagnostics["total_energy"]
    n_p = scene.state.x.shape[0]
    return row | dict(status="ran", energy_error=float(np.max(np.abs(e - e[0]))) / n_p,
                      wall_per_time=wall / T_END, reallocations=len(res.reallocations))


def main():
    rows = []
    for amplitude in AMPLITUDES:
        for dt in DTS:
            for n in SUBSTEPS:
                rows.append(point(amplitude, dt, n))
                print(rows[-1], flush=True)
    OUT.mkdir(exist_ok=True)
    (OUT / "substeps.json").write_text(json.dumps(rows, indent=1))
    write(rows)


def write(rows):
    """``substeps.md`` from the rows (``write(json.load(open("benchmarks/results/substeps.json")))``)."""
    lines = ["# The trade of `sr_substeps` (`benchmarks/substeps.py`)", "",
             "16 × 16 RT (adiabatic, ρ 2 / 6, float64), `soft` r_eq = 0.7 direct, to t = 5. "
             "ω τ: the check's (ω, or the bound ω_G ≥ ω where that sufficed); energy error: "
             "max|E − E_0| per particle, c_s²; wall: seconds per unit simulated time, compiled "
             "(CPU, shared machine).", "",
             "| A | dt | n | status | ω τ | energy error | wall / t |", "|---|---|---|---|---|---|---|"]
    for r in rows:
        ran = r["status"] == "ran"
        wt = f"{r['omega_tau']:.2f}" if r.get("omega_tau") is not None else ""
        lines.append(f"| {r['sr_amplitude']:g} | {r['dt']:g} | {r['sr_substeps']} | {r['status']} | "
                     f"{wt} | {r['energy_error']:.3g} | {r['wall_per_time']:.3g} |" if ran else
                     f"| {r['sr_amplitude']:g} | {r['dt']:g} | {r['sr_substeps']} | {r['status']} | "
                     f"{wt} | | |")
    lines += ["", "Read: the energy error of the adiabatic "
              "scheme's RT is its grid forces' (≈ 0.14 per particle at A = 10 for every dt and n), "
              "so sub-cycling cannot lower it there; what n buys is the pair limit: A = 100 runs "
              "at dt = 0.2 only with n = 16, and at dt = 0.1 its error falls from 1.6 (n = 4, "
              "ω τ = 1.1, warned) to 0.28 (n = 16). dt = 0.5 is the grid's Courant refusal, "
              "which n does not lift. Wall times are a loaded 2-core CPU's: the pair kicks and "
              "list updates, n per step, dominate, so a larger dt at the same dt/n saves little "
              "(A = 10: 25 % from dt 0.05, n = 1 to dt 0.2, n = 4; A = 100: none from dt 0.05, "
              "n = 4 to dt 0.2, n = 16)."]
    (OUT / "substeps.md").write_text("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
