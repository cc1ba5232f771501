"""Why the label-free thermal drop reads a 1/R pressure jump (issue 16, item 3, route (b)).

The scene is ``thermal_drop``'s: ``laplace_drop`` with the quiet-hex law (``cubic`` r_eq 1.0,
A 0.05, direct coupling, TSC, float64, dt 0.05, balanced start), a heavy drop ρ 10.392 (hex
j = 3) of radius R in ρ 4.6188 (hex j = 2), box 4R + 16, **no labels** (χ = 0). Each experiment
separates one candidate cause of the label-free R Δp ≈ 0.29:

* **balance**: the radial momentum balance of the running drop, by moments. With a test field
  Φ = e_r h(r) (``surface_tension._drop_window``: h = r/a² in the disc r < a, 1/r out to b1, ramped to 0
  over the annulus b1 … b2; the regions of ``drop_pressure_jump``, standard a = R − 4, b1 = R + 4,
  b2 = R + 8, wide R − 2, R + 2, R + 6), d/dt Σ_p Φ(x_p)·v_p = Σ_p Φ·F_p + Σ_p v_p·∇Φ·v_p,
  whose time mean is zero. So, divided by 2π: S_grid (the gathered grid acceleration each
  particle feels), S_pair (the pair forces, host side, checked against the scheme's
  ``pair_accelerations``), S_kin (the kinetic term) and S_th (the thermostat's velocity change
  per interval, 10 Δt) sum to zero. For an isotropic stress each S is that part's Δp (disc
  mean − annulus mean; the grid's exactly by summation by parts), so A = Δp − S is the
  anisotropy ∫ (Π_rr − Π_θθ)/r dr over the rim (σ/R of a tension σ), and the measured
  Δp_total = A_grid + A_pair + A_kin − S_th. The forces are sampled twice per thermostat
  interval (after 5 and 10 steps), Δp and S_th once (before the reset).
* **cold**: the loaded lattice at T = 0 with no thermostat, a short run: the jump before melting.
* **T**: the melted drop at T 10⁻⁴ beside 3·10⁻⁴ (``thermal_drop`` has 3·10⁻⁴ and 10⁻³).
* **thermostat**: from the same melted state (25 units with ``thermal_drop``'s thermostat:
  2-cell squares' mean velocity removed, rescaled to T in 4-cell squares, every 10 steps),
  three continuations: ``local`` (that thermostat kept on), ``conserving`` (in each 4-cell square
  only the velocities about the square's mean are rescaled to T: every square's momentum is
  kept, so the thermostat exerts no force on flows longer than 4 cells) and ``off`` (no
  thermostat).
* **frozen B**: melt and ``local`` continuation with the induction step switched off from t = 0
  (``induction.lax_full_step`` returns B^n, an experiment-only patch of this process): B_z stays
  where the start put it, so no advection or diffusion of flux can move the balance.
* **flux**: in every run, the flux Σ B_z and the mass Σ ρ over the nodes r < R − 2, R, R + 2
  at the start, after the melt and at the end.
* **labels**: the ``local`` run with χ = 2 (label = fluid), for route (b) by R (Δp − S).

Units: cells Δ, c_s, Δ/c_s; pressure (particles/cell) c_s²; σ (particles/cell) c_s² Δ.

Usage: ``python benchmarks/drop_jump.py [--radii 6 10] [--exps cold local conserving off] [--T 3e-4]
[--chi 0] [--frozen-b] [--t-avg 25] [--cache DIR] [--pressure-filter compensated] [--report]``; each run
is cached (``.json`` per key, the melted state ``.npz``); ``--frozen-b`` runs in its own process (the
patch is global); ``--report`` writes ``benchmarks/results/drop_jump.{md,json}`` from the cache
(``drop_jump_filtered.*`` with ``--pressure-filter compensated``: the scene's pressure filter,
docs/sweeps-and-fits.md#liquid-heating).
"""

from __future__ import annotations

import argparse
import dataclasses
import hashlib
import json
import math
import os
import pathlib
import sys
import time

import numpy as np

sys.path.insert(0, str(pathlib.Path(__file__).parent))
import thermal_drop as td  # noqa: E402  (imports direct_swings: jax_enable_x64)

OUT = pathlib.Path(__file__).parent / "results"
EVERY, HALF, DR = td.EVERY, td.EVERY // 2, 0.5  # thermostat interval, force sampling, ring width
T_MELT, BLOCK = 25.0, 5.0


def ring_index(r, r_max):
    """0.5-cell ring of each radius ``r`` (−1 beyond ``r_max``)."""
    k = np.floor(r / DR).astype(int)
    return np.where(r < r_max, k, -1)


def ring_sum(k, w, n):
    ok = k >= 0
    return np.bincount(k[ok], w[ok], minlength=n)[:n]


class Probe:
    """The per-snapshot measurements of one drop: compiled grid force, host pair list."""

    def __init__(self, sc):
        import jax

        from jaxpic.forces.pressure import PARITY
        from jaxpic.interp import deposit, gather, stencil
        from jaxpic.schemes.kernels import grid_acceleration

        self.sc = sc
        cfg = sc.config
        self.grid = cfg.grid
        self.c = np.asarray(sc.equilibrium["centre"], float)
        self.R = float(sc.settings["radius"])
        self.r_max = 0.5 * self.grid.lx - 1.0
        self.n = int(self.r_max / DR)
        self.edges = np.arange(self.n + 1) * DR
        self.area = math.pi * (self.edges[1:] ** 2 - self.edges[:-1] ** 2)
        xn, yn = (np.asarray(q) for q in self.grid.node_coordinates())
        self.rn = np.hypot(xn - self.c[0], yn - self.c[1])
        self.kn = ring_index(self.rn, self.r_max)
        self.cnt_n = np.maximum(ring_sum(self.kn, np.ones_like(self.rn), self.n), 1)
        rn = np.where(self.rn > 0, self.rn, 1.0)
        self.node_units = ((xn - self.c[0]) / rn, (yn - self.c[1]) / rn)

        def grid_part(params, x, b):
            st = stencil(cfg.grid, x, cfg.shape)
            rho = deposit(cfg.grid, st)
            return gather(st, grid_acceleration(cfg, params, rho, b), PARITY), rho

        self._grid = jax.jit(grid_part)
        self.law, self.p = cfg.short_range, sc.params.sr
        from jaxpic.forces import short_range as sr

        self.rc = float(sr.cutoff(self.law, self.p))

    def pairs(self, x, species=None):
        """Per-particle pair force ``[n, 2]`` and virial tensor projections (W_rr, W_θθ) about the
        centre, host side (cKDTree, x periodic), unit mass; unlike labels (``species``) weighted
        1 + χ."""
        from scipy.spatial import cKDTree

        from jaxpic import surface_tension as surf

        lx = float(self.grid.lx)
        pts = np.stack([np.mod(x[:, 0], lx), x[:, 1] - x[:, 1].min()], 1)
        box = [lx, 4.0 * (np.ptp(x[:, 1]) + self.rc) + 1.0]
        i, j = cKDTree(pts, boxsize=box).query_pairs(self.rc, output_type="ndarray").T
        d = x[i] - x[j]
        d[:, 0] -= lx * np.round(d[:, 0] / lx)
        r = np.sqrt(np.sum(d * d, axis=1))
        pad = np.full(-len(r) % 65536, 0.5 * self.rc)
        du = np.asarray(surf._du_fn(self.law)(np.concatenate([r, pad]), self.p))[: len(r)]
        g = -du / r  # F_i = g d (repulsive: g > 0)
        if species is not None:
            c = np.asarray(species, np.float64)
            g = g * (1.0 + float(self.p.sr_cross) * (c[i] - c[j]) ** 2)
        f = np.zeros_like(x)
        np.add.at(f, i, g[:, None] * d)
        np.add.at(f, j, -g[:, None] * d)
        er, et = self.units(x)
        w = np.zeros((len(x), 2))
        for end in (i, j):  # ½ (e·d)(e·F) = ½ g (e·d)², each end its own e
            w[:, 0] += np.bincount(end, 0.5 * g * np.sum(er[end] * d, 1) ** 2, len(x))
            w[:, 1] += np.bincount(end, 0.5 * g * np.sum(et[end] * d, 1) ** 2, len(x))
        return f, w

    def units(self, x):
        d = x - self.c
        r = np.hypot(d[:, 0], d[:, 1])
        er = d / np.where(r > 0, r, 1.0)[:, None]
        return er, np.stack([-er[:, 1], er[:, 0]], 1)

    def weights(self, x, regions):
        """Φ = e_r h(r) of ``drop_tension``'s window for particles at ``x``: (h, h′, e_r, e_θ, r)."""
        from jaxpic.surface_tension import _drop_window

        d = x - self.c
        r = np.hypot(d[:, 0], d[:, 1])
        er, et = self.units(x)
        return (*_drop_window(r, regions[0], regions[1]), er, et, r)

    def forces(self, st, regions):
        """The moments (1/2π) Σ_p Φ(x_p)·F_p of the grid and pair forces, the kinetic
        (1/2π) Σ_p v·∇Φ·v, the pair virial's (1/2π) Σ_p (h′ W_rr + (h/r) W_θθ), and the node
        form −(1/2π) Σ_v Φ_v·∇_h(p + B_z²/8π)_v, for each region choice (module docstring)."""
        import jax.numpy as jnp

        from jaxpic.grid import EVEN, ddx, ddy
        from jaxpic.surface_tension import _drop_window

        x = np.asarray(st.x, np.float64)
        a_grid, rho = self._grid(self.sc.params, jnp.asarray(st.x), st.b)
        a_grid, rho = np.asarray(a_grid), np.asarray(rho)
        f_pair, w = self.pairs(x, st.species)
        v = np.asarray(st.v, np.float64)
        v = v - v.mean(axis=0)
        pr = self.sc.params
        P = float(pr.p0) * (rho / float(pr.rho0)) ** float(pr.gamma) + np.asarray(st.b[0]) ** 2 / (8 * math.pi)
        gx, gy = np.asarray(ddx(jnp.asarray(P))), np.asarray(ddy(jnp.asarray(P), EVEN))
        out = {}
        for name, reg in regions.items():
            h, dh, er, et, r = self.weights(x, reg)
            vr, vt = np.sum(v * er, 1), np.sum(v * et, 1)
            hr = h / np.where(r > 0, r, 1.0)
            hn, _ = _drop_window(self.rn, reg[0], reg[1])
            ux, uy = self.node_units
            q = 0.5 / math.pi
            out[name] = dict(grid=q * float(np.sum(h * np.sum(a_grid * er, 1))),
                             pair=q * float(np.sum(h * np.sum(f_pair * er, 1))),
                             pair_vir=q * float(np.sum(dh * w[:, 0] + hr * w[:, 1])),
                             kin=q * float(np.sum(dh * vr**2 + hr * vt**2)),
                             grid_nodes=-q * float(np.sum(hn * (gx * ux + gy * uy))))
        return out

    def nodes(self, st):
        """Node ring means of p + B_z²/8π, B_z, ρ; flux and mass inside r < R − 2, R, R + 2."""
        import jax.numpy as jnp

        from jaxpic.grid import EVEN, ddx, ddy

        _, rho = self._grid(self.sc.params, jnp.asarray(st.x), st.b)
        rho = np.asarray(rho)
        pr = self.sc.params
        bz = np.asarray(st.b[0])
        P = float(pr.p0) * (rho / float(pr.rho0)) ** float(pr.gamma) + bz**2 / (8 * math.pi)
        m = lambda q: ring_sum(self.kn, q, self.n) / self.cnt_n  # noqa: E731
        dx, dy = self.node_units
        fr = -(np.asarray(ddx(jnp.asarray(P))) * dx + np.asarray(ddy(jnp.asarray(P), EVEN)) * dy)
        inside = {f"{g:+g}": (float(bz[self.rn < self.R + g].sum()), float(rho[self.rn < self.R + g].sum()))
                  for g in (-2.0, 0.0, 2.0)}
        return dict(P=m(P), f=m(fr), bz=m(bz), rho=m(rho)), inside

    def thermostat_moment(self, x, dv, regions):
        """(1/2π) Σ_p Φ(x_p)·Δv_p of the thermostat's velocity change Δv ``[n, 2]``."""
        out = {}
        for name, reg in regions.items():
            h, _, er, _, _ = self.weights(x, reg)
            out[name] = 0.5 / math.pi * float(np.sum(h * np.sum(dv * er, 1)))
        return out


def conserving(v, T, x):
    """In each ``td.HOT``-cell square, the velocities about the square's mean rescaled to T (per
    component): each square's momentum kept."""
    v = np.array(v, np.float64)
    key = np.floor(x[:, 0] / td.HOT).astype(int) * 100000 + np.floor(x[:, 1] / td.HOT).astype(int)
    k = np.unique(key, return_inverse=True)[1]
    cnt = np.bincount(k)
    mean = np.stack([np.bincount(k, v[:, c]) / cnt for c in range(2)], 1)[k]
    u = v - mean
    t_now = 0.5 * np.bincount(k, np.sum(u**2, 1)) / cnt
    return mean + u * np.sqrt(T / np.where(t_now > 0, t_now, T))[k][:, None]


def _key_file(cache, key, ext):
    return cache / (hashlib.md5(json.dumps(key, sort_keys=True).encode()).hexdigest() + ext)


def check_pairs(sc, probe):
    """Max |host pair force − the scheme's pair_accelerations| at the loaded state."""
    from jaxpic.schemes.kernels import pair_accelerations, with_neighbors

    st = with_neighbors(sc.config, sc.state)
    a = np.asarray(pair_accelerations(sc.config, sc.params, st.x, st.neighbors, st.species))
    f, _ = probe.pairs(np.asarray(st.x, np.float64), st.species)
    return float(np.max(np.abs(a - f))), float(np.max(np.abs(a)))


def _filter_key():
    """The scene's pressure filter in a cache key (absent for the paper's ``"none"``, so the
    unfiltered cache keeps its keys)."""
    return {} if td.PRESSURE_FILTER == "none" else {"pressure_filter": td.PRESSURE_FILTER}


def melt(cache, R, T, t_melt=T_MELT, seed=0, chi=0.0, frozen_b=False):
    """The melted state (x, v, b, t) after ``t_melt`` units of ``thermal_drop``'s thermostat."""
    import jax.numpy as jnp

    import jaxpic

    f = _key_file(cache, dict(kind="melt", R=R, T=T, t=t_melt, seed=seed, v=1) | ({"chi": chi} if chi else {})
                  | ({"frozen": True} if frozen_b else {}) | _filter_key(), ".npz")
    if f.exists():
        return dict(np.load(f))
    sc = td.scene(R, chi)
    st = sc.state
    x0 = np.asarray(st.x, np.float64)
    c = np.asarray(sc.equilibrium["centre"], float)
    rng = np.random.default_rng(seed)
    st = dataclasses.replace(st, v=jnp.asarray(td.thermostat(rng.normal(0, math.sqrt(T), x0.shape), T, x0, c)))
    n = int(round(t_melt / float(sc.params.dt))) // EVERY
    for _ in range(n):
        st = jaxpic.simulate(dataclasses.replace(sc, state=st), EVERY, save_every=EVERY, progress=False).state
        vv = np.asarray(st.v, np.float64)
        st = dataclasses.replace(st, v=jnp.asarray(td.thermostat(vv - vv.mean(0), T, np.asarray(st.x), c)))
    out = dict(x=np.asarray(st.x), v=np.asarray(st.v), b=np.asarray(st.b), t=float(st.t), step=int(st.step))
    np.savez(f, **out)
    return out


def run(cache, R, T, mode, t_avg, frozen_b=False, t_melt=T_MELT, chi=0.0):
    """One instrumented continuation: ``mode`` in local / conserving / off (from the melted state)
    or ``cold`` (the loaded lattice, T = 0, no thermostat)."""
    import jax.numpy as jnp

    import jaxpic
    from jaxpic.schemes.kernels import with_neighbors

    key = dict(kind="run", R=R, T=T, mode=mode, t_avg=t_avg, frozen=frozen_b, t_melt=t_melt, v=6) | (
        {"chi": chi} if chi else {}) | _filter_key()
    f = _key_file(cache, key, ".json")
    if f.exists():
        return json.loads(f.read_text())
    sc = td.scene(R, chi)
    probe = Probe(sc)
    out = dict(key, check_pairs=check_pairs(sc, probe), n_particles=int(sc.state.x.shape[0]))
    x0 = np.asarray(sc.state.x, np.float64)
    inside0 = np.hypot(x0[:, 0] - probe.c[0], x0[:, 1] - probe.c[1]) < R
    nodes0, flux0 = probe.nodes(sc.state)
    out["start"] = dict(nodes={k: v.tolist() for k, v in nodes0.items()}, flux=flux0,
                        jump=td.measure(sc, sc.state, np.zeros_like(x0), inside0))
    st = sc.state
    if mode != "cold":
        m = melt(cache, R, T, t_melt, chi=chi, frozen_b=frozen_b)
        st = with_neighbors(sc.config, dataclasses.replace(
            st, x=jnp.asarray(m["x"]), v=jnp.asarray(m["v"]), b=jnp.asarray(m["b"]),
            t=jnp.asarray(m["t"], st.t.dtype), step=jnp.asarray(m["step"], st.step.dtype)))
        nodes1, flux1 = probe.nodes(st)
        out["melted"] = dict(nodes={k: v.tolist() for k, v in nodes1.items()}, flux=flux1)
    regions = {"": (R - 4.0, R + 4.0, R + 8.0), "_w": (R - 2.0, R + 2.0, R + 6.0)}
    dt = float(sc.params.dt)
    n = int(round(t_avg / dt)) // EVERY
    acc, series, moments = {}, [], []
    t0 = time.time()
    for i in range(n):
        for _ in range(2):  # forces after 5 and 10 steps
            st = jaxpic.simulate(dataclasses.replace(sc, state=st), HALF, save_every=HALF, progress=False).state
            moments.append(dict(t=float(st.t), **{k + suf: v for suf, d in probe.forces(st, regions).items()
                                                  for k, v in d.items()}))
        nd, flux = probe.nodes(st)
        for k, v in nd.items():
            acc[k] = acc.get(k, 0.0) + v / n
        x = np.asarray(st.x, np.float64)
        vv = np.asarray(st.v, np.float64)
        vm = vv - vv.mean(axis=0)
        j = td.measure(sc, st, vm, inside0)
        row = dict(t=float(st.t), flux=flux, **{k: j[k] for k in j if not k.startswith("rho_") or k.endswith("_w")})
        if mode in ("local", "conserving"):
            v_new = td.thermostat(vm, T, x, probe.c) if mode == "local" else conserving(vv, T, x)
            row |= {"th" + k: v / (EVERY * dt) for k, v in probe.thermostat_moment(x, v_new - vv, regions).items()}
            st = dataclasses.replace(st, v=jnp.asarray(v_new, st.v.dtype))
        series.append(row)
        if i % 10 == 9:
            print(f"  R {R} T {T:g} {mode}{' frozen-B' if frozen_b else ''} {i + 1}/{n} {time.time() - t0:.0f}s "
                  f"dp_w {row['total_w']:+.5f}", flush=True)
    shape = td.shape(np.asarray(st.x, np.float64), inside0, probe.c, float(probe.grid.lx))
    out |= dict(wall_s=time.time() - t0, loadavg=os.getloadavg()[0], series=series, moments=moments,
                nodes={k: v.tolist() for k, v in acc.items()}, edges=probe.edges.tolist(), shape_end=shape)
    f.write_text(json.dumps(out))
    return out


def balance(r, suf):
    """Time means (± 5-unit block errors) of the measured jump's parts and of the force moments
    for one region choice (``""`` standard, ``"_w"`` wide): Δp_total = A_pair + A_kin − S_th
    in steady state, with A_pair = ΔP_pair − S_pair (the pair stress's anisotropy over the
    rim, the curved interface's σ/R) and A_kin = ΔP_kin − S_kin; d/dt Σ Φ·v = 0 makes the
    residual S_grid + S_pair + S_kin + S_th zero."""
    ms, ss = r["moments"], r["series"]
    bs = lambda rows, k: td.block_stats([q["t"] for q in rows], [q[k] for q in rows], BLOCK)  # noqa: E731
    out = {k: bs(ss, k + suf) for k in ("grid", "pair", "kin", "total")}
    out |= {"S_" + k: bs(ms, k + suf) for k in ("grid", "pair", "pair_vir", "kin", "grid_nodes")}
    out["S_th"] = bs(ss, "th" + suf) if "th" + suf in ss[0] else (0.0, 0.0, 0)
    m = {k: v[0] for k, v in out.items()}
    out["A_pair"] = m["pair"] - m["S_pair"]
    out["A_pair_vir"] = m["pair"] - m["S_pair_vir"]
    out["A_kin"] = m["kin"] - m["S_kin"]
    out["grid_artefact"] = m["grid"] - m["S_grid"]
    out["residual"] = m["S_grid"] + m["S_pair"] + m["S_kin"] + m["S_th"]
    at = {q["t"]: q for q in ms}  # the moments at each series snapshot (the same state)
    rows = [dict(t=q["t"], total=q["total" + suf] - sum(at[q["t"]][k + suf] for k in ("grid", "pair", "kin")),
                 **{k: q[k + suf] - at[q["t"]][k + suf] for k in ("grid", "pair", "kin")}) for q in ss if q["t"] in at]
    for k in ("total", "grid", "pair", "kin"):  # per snapshot: Δp − S, the anisotropy (σ/R), steady or not
        out["A_" + k + "_snap"] = bs(rows, k)
    out["A_total"] = out["A_total_snap"]
    return out


def flux_summary(r):
    """Flux Σ B_z and mass Σ ρ over the nodes r < R + g at the start, after the melt and at the
    end of the run, and the change of flux per mass (%) from the start."""
    out = {}
    for g in ("-2", "+0", "+2"):
        b0, m0 = r["start"]["flux"][g]
        rows = [("start", b0, m0)] + ([("melted", *r["melted"]["flux"][g])] if "melted" in r else [])
        rows.append(("end", *r["series"][-1]["flux"][g]))
        out[g] = {k: dict(flux=b, mass=m, per_mass_pct=100 * (b / m / (b0 / m0) - 1)) for k, b, m in rows}
    return out


def report(cache):
    runs = [json.loads(f.read_text()) for f in sorted(cache.glob("*.json"))]
    runs = [r for r in runs if r.get("kind") == "run" and r.get("v") == 6
            and r.get("pressure_filter", "none") == td.PRESSURE_FILTER]
    order = {"cold": 0, "local": 1, "conserving": 2, "off": 3}
    runs.sort(key=lambda r: (r.get("chi", 0.0), r["R"], r["frozen"], r["T"], order[r["mode"]]))
    tag = "" if td.PRESSURE_FILTER == "none" else "_filtered"
    res = dict(command="python benchmarks/drop_jump.py --report" + (f" --pressure-filter {td.PRESSURE_FILTER}" if tag else ""),
               pressure_filter=td.PRESSURE_FILTER, runs=[])
    for r in runs:
        row = {"chi": r.get("chi", 0.0)} | {k: r[k] for k in ("R", "T", "mode", "frozen", "t_avg", "t_melt", "n_particles", "wall_s", "loadavg",
                                 "check_pairs", "shape_end")}
        row["balance"] = {reg: balance(r, suf) for reg, suf in (("standard", ""), ("wide", "_w"))}
        row["flux"] = flux_summary(r)
        row["start_jump"] = {k: r["start"]["jump"][k] for k in ("grid_w", "pair_w", "total_w", "grid", "pair", "total")}
        row["series"] = [{k: round(q[k], 6) for k in ("t", "total", "total_w", "grid_w", "pair_w")} for q in r["series"]]
        res["runs"].append(row)
    OUT.mkdir(exist_ok=True)
    (OUT / f"drop_jump{tag}.json").write_text(json.dumps(res, indent=1))
    write_md(res, OUT / f"drop_jump{tag}.md")
    print((OUT / f"drop_jump{tag}.md").read_text())


def write_md(res, path):
    name = lambda r: f"{r['mode']}{' frozen B' if r['frozen'] else ''}{' χ %.4g' % r['chi'] if r['chi'] else ''}"  # noqa: E731
    e3 = lambda m: f"{m[0] * 1e3:+.1f} ± {m[1] * 1e3:.1f}" if m[2] > 1 else f"{m[0] * 1e3:+.1f}"  # noqa: E731
    filtered = res.get("pressure_filter", "none") != "none"
    runs_of = ("`--radii 6 10 --exps local` with `--chi 0`, `--chi 2` and `--chi` at the fitted liquid's χ "
               f"(`liquid_fit.md`), each with `--pressure-filter {res.get('pressure_filter')}` (see the script's "
               "docstring; 5–30 min a run at a load of 4–5 on two cores). " if filtered else
               "`--radii 6 --exps cold local conserving off`, `--radii 10 --exps local conserving`, `--radii 6 10 --exps "
               "local --chi 2`, `--radii 6 10 --exps local --frozen-b` and `--radii 6 --exps local --T 1e-4` (see the "
               "script's docstring; 3–9 min a run at a load of 7–12 on two cores). ")
    L = ["# The label-free thermal drop's jump: what holds it" + (" (pressure filter on)" if filtered else ""), "",
         f"Generated by `{res['command']}` from the cached runs of " + runs_of + 
         "Label-free (χ 0) quiet-hex drop, ρ 10.392 in 4.6188, box 4R + 16, TSC, direct, `cubic` r_eq 1.0, A 0.05, "
         "dt 0.05. Melted 25 units with `thermal_drop`'s thermostat, then each continuation averaged over t_avg; "
         "`cold`: the loaded lattice at T 0, no thermostat. Pressures and moments in 10⁻³ (particles/cell) c_s²; "
         "errors: 5-unit block means. Δp: `drop_pressure_jump` + kinetic (the regions' means). S: the force "
         "moments (1/2π) Σ_p Φ(x_p)·F_p with Φ = e_r h(r) (module docstring): S_grid is what the grid's force does, "
         "ΔP_grid − S_grid = A_grid the part of the measured grid jump no force carries; A_pair = ΔP_pair − S_pair the "
         "pair stress's anisotropy across the rim (exact pair forces); A_kin = ΔP_kin − S_kin; S_th the thermostat's. "
         "Steady state: residual = S_grid + S_pair + S_kin + S_th = 0 and Δp_total = A_grid + A_pair + A_kin − S_th.", ""]
    for reg in ("wide", "standard"):
        L += [f"**Regions {reg}** ({'r < R − 2 against R + 2 … R + 6' if reg == 'wide' else 'r < R − 4 against R + 4 … R + 8'}):", "",
              "| R | T | run | t_avg | Δp grid | Δp pair | Δp kin | Δp total | S_grid | A_grid | A_pair | A_kin | S_th | residual "
              "| R Δp total | R A_grid | R A_pair | −R S_th | R (Δp − S) per snapshot |", "|" + "---|" * 19]
        for r in res["runs"]:
            b = r["balance"][reg]
            R = r["R"]
            L.append(f"| {R:g} | {r['T']:g} | {name(r)} | {r['t_avg']:g} | {e3(b['grid'])} | {e3(b['pair'])} | {e3(b['kin'])} | "
                     f"{e3(b['total'])} | {e3(b['S_grid'])} | {b['grid_artefact'] * 1e3:+.1f} | {b['A_pair'] * 1e3:+.1f} | "
                     f"{b['A_kin'] * 1e3:+.2f} | {e3(b['S_th'])} | {b['residual'] * 1e3:+.1f} | {R * b['total'][0]:+.3f} | "
                     f"{R * b['grid_artefact']:+.3f} | {R * b['A_pair']:+.3f} | {-R * b['S_th'][0]:+.3f} | "
                     f"{R * b['A_total'][0]:+.3f} ± {R * b['A_total'][1]:.3f} |")
        L.append("")
    L += ["**The anisotropy by part**, per snapshot (R (Δp_X − S_X) at each interval's end, mean ± 5-unit block "
          "error; σ units, (particles/cell) c_s² Δ):", "",
          "| R | T | run | wide: grid | pair | kin | total | standard: grid | pair | kin | total |", "|" + "---|" * 11]
    pm = lambda R, m: f"{R * m[0]:+.3f} ± {R * m[1]:.3f}"  # noqa: E731
    for r in res["runs"]:
        if r["mode"] == "cold":
            continue
        R = r["R"]
        cells = [pm(R, r["balance"][reg][f"A_{k}_snap"]) for reg in ("wide", "standard") for k in ("grid", "pair", "kin", "total")]
        L.append(f"| {R:g} | {r['T']:g} | {name(r)} | " + " | ".join(cells) + " |")
    L += ["", "**The labels' σ_b by the anisotropy**, R (A(χ) − A(χ 0)) of the `local` runs, against route (a) "
          + ("0.0466 ± 0.0015 at χ 2 (`thermal_tension_filtered.md`):" if filtered else
             "0.0456 ± 0.0014 and route (d) 0.0545 ± 0.0039 (T 3·10⁻⁴, `thermal_tension.md`):"), "",
          "| R | χ | regions | pair part | pair + kinetic (`sigma_fluid`) | grid part | total |", "|---|---|---|---|---|---|---|"]
    for R in sorted({r["R"] for r in res["runs"]}):
        by = {r["chi"]: r for r in res["runs"] if r["R"] == R and r["mode"] == "local" and not r["frozen"] and r["T"] == 3e-4}
        for chi in sorted(c for c in by if c != 0.0 and 0.0 in by):
            for reg in ("wide", "standard"):
                d = lambda k: (by[chi]["balance"][reg][k][0] - by[0.0]["balance"][reg][k][0],  # noqa: E731, B023
                               math.hypot(by[chi]["balance"][reg][k][1], by[0.0]["balance"][reg][k][1]))  # noqa: B023
                fluid = (d("A_pair_snap")[0] + d("A_kin_snap")[0], math.hypot(d("A_pair_snap")[1], d("A_kin_snap")[1]))
                L.append(f"| {R:g} | {chi:.4g} | {reg} | {pm(R, d('A_pair_snap'))} | {pm(R, fluid)} | {pm(R, d('A_grid_snap'))} | "
                         f"{pm(R, d('A_total_snap'))} |")
    L += ["", "**Checks**: the node form −(1/2π) Σ_v Φ_v·∇_h P_v against the regions' Δp grid (exact by summation by parts "
          "where P is flat at the regions' edges), the virial-linearised pair moment (per-particle W_rr, W_θθ), and the host "
          "pair forces against the scheme's `pair_accelerations` at the loaded state (max |diff|, max |a|):", "",
          "| R | T | run | wide: Δp grid, S_grid_nodes | wide: A_pair exact, virial | pair forces |", "|---|---|---|---|---|---|"]
    for r in res["runs"]:
        b = r["balance"]["wide"]
        L.append(f"| {r['R']:g} | {r['T']:g} | {name(r)} | {b['grid'][0] * 1e3:+.1f}, {b['S_grid_nodes'][0] * 1e3:+.1f} | "
                 f"{b['A_pair'] * 1e3:+.1f}, {b['A_pair_vir'] * 1e3:+.1f} | {r['check_pairs'][0]:.1e}, {r['check_pairs'][1]:.2f} |")
    L += ["", "**Flux and mass** inside r < R (nodes; Σ B_z, Σ ρ) and the flux per mass against the start (%), at R − 2, R, R + 2:", "",
          "| R | T | run | Σρ start → end (r < R) | ΣB_z start → end (r < R) | flux/mass R − 2: melted, end | R: melted, end | R + 2: melted, end |",
          "|---|---|---|---|---|---|---|---|"]
    for r in res["runs"]:
        f = r["flux"]
        pct = lambda g: ", ".join(f"{f[g][k]['per_mass_pct']:+.2f}" for k in ("melted", "end") if k in f[g])  # noqa: E731
        L.append(f"| {r['R']:g} | {r['T']:g} | {name(r)} | {f['+0']['start']['mass']:.1f} → {f['+0']['end']['mass']:.1f} | "
                 f"{f['+0']['start']['flux']:.1f} → {f['+0']['end']['flux']:.1f} | {pct('-2')} | {pct('+0')} | {pct('+2')} |")
    L += ["", "**Shape at the end** (`thermal_drop.shape`: R_½, 10–90 % width, rim rms, centre offset):", "",
          "| R | T | run | R_½ | width | rim rms | centre |", "|---|---|---|---|---|---|---|"]
    for r in res["runs"]:
        s = r["shape_end"]
        L.append(f"| {r['R']:g} | {r['T']:g} | {name(r)} | {s['r_half']:.2f} | {s['width']:.2f} | {s['rim_rms']:.2f} | "
                 f"{math.hypot(s['cx'], s['cy']):.3f} |")
    path.write_text("\n".join(L) + "\n")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cache", type=pathlib.Path, default=pathlib.Path("/tmp/drop_jump"))
    ap.add_argument("--radii", type=float, nargs="*", default=[6.0, 10.0])
    ap.add_argument("--exps", nargs="*", default=["cold", "local", "conserving", "off"])
    ap.add_argument("--T", type=float, default=3e-4)
    ap.add_argument("--t-avg", type=float, default=25.0)
    ap.add_argument("--t-cold", type=float, default=10.0)
    ap.add_argument("--chi", type=float, default=0.0)
    ap.add_argument("--frozen-b", action="store_true")
    ap.add_argument("--pressure-filter", default="none", help="the scene's pressure_filter (outputs tagged _filtered)")
    ap.add_argument("--report", action="store_true")
    args = ap.parse_args()
    td.PRESSURE_FILTER = args.pressure_filter
    args.cache.mkdir(parents=True, exist_ok=True)
    if args.report:
        return report(args.cache)
    if args.frozen_b:
        from jaxpic import induction

        induction.lax_full_step = lambda b, b_half, v_half, components, dt: b  # B_z frozen in place
    for R in args.radii:
        for e in args.exps:
            r = run(args.cache, R, 0.0 if e == "cold" else args.T, e, args.t_cold if e == "cold" else args.t_avg,
                    frozen_b=args.frozen_b, chi=args.chi)
            for suf in ("", "_w"):
                q = balance(r, suf)
                print(f"R {R} {e} T {r['T']:g} frozen {args.frozen_b} {suf or 'std'}: "
                      + " ".join(f"{k} {v[0] if isinstance(v, tuple | list) else v:+.4f}" for k, v in q.items()), flush=True)


if __name__ == "__main__":
    main()
