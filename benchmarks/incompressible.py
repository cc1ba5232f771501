"""Time to solution: the incompressible θ-scheme at large dt against the adiabatic scheme.

The paper's Rayleigh–Taylor run (64 x 64, m = 1, float32, CIC) to t = 100:

* adiabatic at its largest stable dt, 0.2 (Courant 1.3; 0.3 goes non-finite, see
  ``jaxpic.stability``), judged against its own theory (compressible, 0.0484);
* incompressible (CG 1e-6) at dt = 0.25, 0.5, 1, 2, 4, judged against the diffuse incompressible
  theory (0.0477); CG at tol 1e-5 at dt = 1, 2, 4; and SOR (1e-6) at dt = 0.5.

Why a second tolerance: ``tol`` is absolute, on max|∇·U|. The right-hand side of the projection
grows with the gravity impulse g θΔt, and in float32 a residual of 1e-6 is then close to the
round-off of A ψ, so CG crawls (42 iterations at dt = 2, 58 at dt = 4, against 10–12 at 1e-5).
The growth rate is the same at both tolerances (to the 0.1 % printed).

For each: the measured growth rate and its error; the wall time of the whole ``simulate`` run
once compiled (best of 3) (the time to solution; the first, compiling call beside it); the step time on
the state at t = 50 (best of 5 warm 20-step rollouts) and the solver's share of it (a jitted
projection alone on that state, warm-started as in the run).

Run: ``python benchmarks/incompressible.py`` (≈3 min on 2 shared cores). Writes
``benchmarks/results/incompressible.{md,json}``; ``benchmarks/tradeoff.py --replot`` then adds
the points to ``tradeoff.png``.
"""

from __future__ import annotations

import json
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
T_END = 100.0


def _best(fn, repeats=5):
    import jax

    jax.block_until_ready(fn())
    best = float("inf")
    for _ in range(repeats):
        t0 = time.perf_counter()
        jax.block_until_ready(fn())
        best = min(best, time.perf_counter() - t0)
    return best


def _timed(fn):
    t0 = time.perf_counter()
    fn()
    return time.perf_counter() - t0


def solver_time(scene, state):
    """Seconds of one projection on ``state`` (deposit + solve), warm-started from its pressure."""
    import jax

    from jaxpic import solvers
    from jaxpic.interp import deposit, stencil
    from jaxpic.schemes.adiabatic import fluid_velocity
    from jaxpic.schemes.incompressible import grid_acceleration, smooth

    cfg, p = scene.config, scene.params
    st = stencil(cfg.grid, state.x, cfg.shape)
    rho = deposit(cfg.grid, st)
    k = solvers.coefficients(smooth(rho, cfg.smooth))
    # the right-hand side the next step's solver sees: the divergence of Ũ (eq. 12)
    u = fluid_velocity(cfg, st, state.v, rho) + grid_acceleration(cfg, p, rho, None) * (p.theta * p.dt)
    u = u.at[1, :, 0].set(0.0).at[1, :, -1].set(0.0)
    b = -solvers.divergence(u)
    psi0 = state.pressure * (p.theta * p.dt)
    f = jax.jit(lambda k, b, psi0: solvers.solve(cfg.solver, k, b, psi0, tol=cfg.tol,
                                                  max_iter=cfg.max_iter, omega=p.omega))
    return _best(lambda: f(k, b, psi0))


def run_one(scheme, dt, solver="cg", tol=1e-6):
    import jax

    from jaxpic.diagnostics import measure_growth
    from jaxpic.scenes import rayleigh_taylor
    from jaxpic.schemes import make_step
    from jaxpic.simulate import simulate, trajectory

    kw = dict(scheme="incompressible", solver=solver, tol=tol) if scheme == "incompressible" else {}
    scene = rayleigh_taylor(dt=dt, **kw)
    n_steps = int(round(T_END / dt))
    save_every = max(1, round(0.5 / dt))
    n_steps -= n_steps % save_every
    go = lambda: simulate(scene, n_steps, save_every=save_every, chunk=n_steps, progress=False)  # noqa: E731
    t0 = time.perf_counter()
    d = go().diagnostics
    wall_cold = time.perf_counter() - t0
    wall = min(_timed(go) for _ in range(3))  # warm: the time to solution once compiled
    fit = measure_growth(d["t"], d["mode_amplitude"], d["kinetic_energy"])
    theory = float(scene.theory["growth_rate"])
    step = make_step(scene.config)
    half = jax.jit(trajectory(step, n_steps // 2))(scene.state, scene.params)[0]  # t = 50
    run = jax.jit(trajectory(step, 20))
    step_s = _best(lambda: run(half, scene.params)) / 20
    row = dict(scheme=scheme, solver=solver if scheme == "incompressible" else "-",
               tol=tol if scheme == "incompressible" else np.nan, dt=dt,
               n_steps=n_steps, growth=fit["growth_rate"], theory=theory,
               error=fit["growth_rate"] / theory - 1.0, window=fit["t_window"], wall=wall,
               wall_cold=wall_cold, step_s=step_s, cost=step_s / dt, solver_share=np.nan,
               iterations=np.nan)
    if scheme == "incompressible":
        row["solver_share"] = solver_time(scene, half) / step_s
        row["iterations"] = float(np.mean(d["solver_iterations"][1:]))
    return row


def load_note():
    """What the machine was doing: timings on 2 shared cores mean little without it."""
    import os

    return (f"{os.cpu_count()} CPU cores; load average {os.getloadavg()[0]:.1f} when the "
            "table was written.")


def main():
    rows = [run_one("adiabatic", 0.2)]
    for dt in (0.25, 0.5, 1.0, 2.0, 4.0):
        rows.append(run_one("incompressible", dt))
    for dt in (1.0, 2.0, 4.0):
        rows.append(run_one("incompressible", dt, tol=1e-5))
    rows.append(run_one("incompressible", 0.5, "sor"))
    ref = rows[0]
    lines = ["| scheme | solver | tol | dt | steps | growth | theory | error | wall s (warm) | "
             "wall s (with compile) | speed-up (warm wall) | step ms at t = 50 | solver share | "
             "iterations / step |", "|" + " --- |" * 14]
    for r in rows:
        lines.append(
            f"| {r['scheme']} | {r['solver']} | "
            + ("-" if np.isnan(r["tol"]) else f"{r['tol']:.0e}") + f" | {r['dt']:g} | {r['n_steps']} | {r['growth']:.4f} | "
            f"{r['theory']:.4f} | {100 * r['error']:+.1f}% | {r['wall']:.2f} | "
            f"{r['wall_cold']:.1f} | {ref['wall'] / r['wall']:.1f}x | {1e3 * r['step_s']:.1f} | "
            + ("-" if np.isnan(r["solver_share"]) else f"{100 * r['solver_share']:.0f}%") + " | "
            + ("-" if np.isnan(r["iterations"]) else f"{r['iterations']:.1f}") + " |")
    md = ["# Incompressible θ-scheme against the adiabatic scheme: RT m = 1 to t = 100", "",
          "Generated by `python benchmarks/incompressible.py` (float32, CIC, 64 x 64, 31,482 "
          "particles). Each scheme is judged against its own exact linear theory (adiabatic: "
          "compressible with B_z; incompressible: diffuse incompressible). "
          f"{load_note()}", ""] + lines + [""]
    out = HERE / "results"
    (out / "incompressible.md").write_text("\n".join(md))
    (out / "incompressible.json").write_text(json.dumps(rows, indent=1, allow_nan=True))
    print("\n".join(lines))


if __name__ == "__main__":
    main()
