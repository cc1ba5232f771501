"""Does a force put straight on the particles see the grid's filter? Route (d)'s slope tested with a tether (issue 16).

Route (d) turns the labels' Δγ² into σ through the theory's slope S_m = dΔγ²/dσ. The grid-only
σ = 0 rates are F_m = (measured/theory)² under the theory on γ² (docs/sweeps-and-fits.md
#sigma0-filter). The labels' pair force is *direct* (added to the particles), so the question is
whether its Δγ² carries F_m too. Here a known direct interfacial force answers it:

* **Tether.** Every particle loaded within ``BAND_W`` of the interface (|y0 − y_int| < 0.5 cells:
  3 lattice rows, n_s = 8 particles per unit length on both profiles) gets a_y = −K (y_p − y_p0)
  toward its own loaded height (x free). It is zero on the loaded state. The kick Δt·a_t(x^n) is
  added to v^{n−1/2} before the scheme's step (``tethered_step``), so the step's
  v^{n+1/2} = v^{n−1/2} + Δt [a_grid(x^n) + a_t(x^n)] is the one its drift uses: the leapfrog's
  kick, drift. Only the scheme's internal v^n (its step 5, the fluid velocity of B's half step)
  carries Δt/2·a_t extra, an O(Δt²) term in B^{n+1}; a run at Δt/2 checks the order.
* **Its theory.** An interface force per unit length f = −K n_s ξ_y acts as a tension
  σ_eff(k) = K n_s / k² (sharp interface: γ² = k[(ρ2 − ρ1) g − K n_s]/(ρ1 + ρ2)). On the finite
  band, first order in K on the σ = 0 eigenmode of ``diffuse_compressible`` (on the run's own
  t = 0 deposited profile, as ``sigma0_filter``): Δγ²_B = K Σ_band ξ_y(y_p0)² / Σ ρ|ξ|², which
  is ``thermal_growth_profile.first_order_slope`` (route (d)'s slope B) with the band particles'
  heights as the weight, times σ_eff. Beside it: Δγ²_A, the secant of ``diffuse_compressible`` at
  σ = σ_eff (σ spread over ρ_dep'/[ρ], route (d)'s slope A), its first-order slope (the size of
  the theory's own curvature in K), B on the grid-view mode (``sigma0_filter``'s ρ_dep smoothed
  again by TSC, at the nodes), and the sharp-interface k K n_s/(ρ1 + ρ2).
* **Runs** (cold, grid-only, seeded as the scene seeds, eqs. 24–25, at ``AMPLITUDES`` 1e-4 and the
  scene's 1e-3 c_s; ``sigma0_filter``'s ``hex`` and ``tanh`` profiles, TSC, 32², dt 0.05, to
  ``T_END`` 60): m = 2, 3, 4 at K = 0, K_m/4, K_m/2 and K_m, with K_m set so that
  Δγ²_B/γ²(K = 0) ≈ 0.25 (``choose_K``, from the first seed's K = 0 run); hex m = 3 also at
  dt 0.025 (K 0 and K_m). ``WIDE``: the same at seed 1e-4 with a band twice as wide
  (|y0 − y_int| < 1: 5 rows, n_s = 13), hex only.
* **Rates.** a = |Σ v_y e^{ikx}|/N (``diagnostics.mode_amplitude``). The late rate is one line
  through ln a over ``LATE`` (t 20–35, quiet_hex's and sigma0_filter's window) and ``LATE2``
  (35–50); the 10-unit slopes of ln a are kept. Δγ²_meas = γ²(0) − γ²(K), same seed; its ± is half
  the range of the 5-unit slopes of ln(a_K/a_0) inside the window, times γ0 + γK (the seed's
  common transient cancels in the ratio). Beside it, the band's own displacement harmonic's Δγ².
* **Verdict.** R = Δγ²_meas / Δγ²_B (unfiltered theory) at each K, and R_0, that of the K → 0
  slope (least squares Δγ² = aK + bK² over the three K). R ≈ 1: the direct force is not
  filtered; R ≈ F_m (the K = 0 runs' own (late/theory)²): it is.
* **The runs' own mode** (second method for the slope). q = Σ_band v_y² / Σ_all |v|² of the
  run's k-harmonic velocity, row by row of the loaded lattice (``share``), mean over the window:
  first order in K on the particles' own mode, Δγ² = K q(0); if the linear system is
  self-adjoint, dΔγ²/dK = q(K) at every K, so Δγ² = ∫_0^K q dK (trapezoids over 0, K/4, K/2, K).
  Also the band's v_y (and displacement) harmonic over that of its untethered neighbour rows
  (w ≤ |y0 − y_int| < w + 1, w the band's half width), against the theory mode's ratio at the same rows: how far the
  tethered rows slip against the rest.
* **Static check of n_s.** The band displaced by δ cos(kx) (δ = 1e-3 cells), the wrapper's own
  force summed: f_k = (2/L_x) Σ a_y cos(k x_p) must be −K n_s δ.

Units: cells Δ, c_s, Δ/c_s; γ in c_s/Δ; K in (c_s/Δ)² (a_y per unit displacement); n_s in
particles per cell of interface length; σ_eff in (particles/cell) c_s² Δ.

Usage: ``python benchmarks/direct_force_slope.py [--cache /tmp/direct_force_slope]``; writes
``benchmarks/results/direct_force_slope.{md,json}``. Runs are cached per key (``.npz``). On one
shared core (load 3.4) each 32² run (7648 particles, 1200 steps) took 4.2–6.5 s after its compile
(48 runs, 245 s; plus the two dt checks and the wide band's 12), each theory about 2 s: the whole
set about 9 min uncached, 18 s cached.
"""

from __future__ import annotations

import argparse
import dataclasses
import hashlib
import json
import math
import pathlib
import sys
import time
import warnings

import numpy as np

sys.path.insert(0, str(pathlib.Path(__file__).parent))
import sigma0_filter as sf  # noqa: E402  (sets jax_enable_x64)
import thermal_growth_profile as tgp  # noqa: E402

OUT = pathlib.Path(__file__).parent / "results"
PROFILES, SHAPE, MODES = ("hex", "tanh"), "tsc", (2, 3, 4)
BAND_W = 0.5  # cells: the band |y0 − y_int| < BAND_W is tethered
T_END, EVERY_T = 60.0, 0.5  # run length and record interval, Δ/c_s
LATE = sf.LATE  # (20, 35)
LATE2 = (35.0, 50.0)  # the later window: the tethered runs' slopes still rise through LATE
FRACTIONS = {"0": 0.0, "K/4": 0.25, "K/2": 0.5, "K": 1.0}  # runs per m, as fractions of K_m
NEIGHBOUR = 1.0  # cells: the rows with w ≤ |y0 − y_int| < w + 1, the band's untethered neighbours
WIDE = dict(w=1.0, profiles=("hex",), amp=1e-4)  # the wider band's check (5 rows, n_s = 13)
TARGET = 0.25  # Δγ²_B / γ²(K = 0) at K_m
DT_CHECK = dict(profile="hex", m=3, dt=0.025)
DELTA = 1e-3  # cells, the static check's displacement
AMPLITUDES = (1e-4, 1e-3)  # seeds, c_s: 1e-3 is the scene's; at it the interface rows go nonlinear after t ≈ 35


def scene(profile, m, dt, amp=AMPLITUDES[0]):
    from jaxpic.scenes import rayleigh_taylor

    kw = dict(sf.scene_kw(profile, SHAPE, 1, m), dt=dt, amplitude=amp)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # check_mode's short-λ caveat (the filter): the point here
        return kw, rayleigh_taylor(**kw)


def band(sc, kw, w=BAND_W):
    """Loaded heights y0 [N] and the band mask [N] (|y0 − y_int| < w)."""
    y0 = np.asarray(sc.state.x)[:, 1]
    return y0, np.abs(y0 - kw["y_int"]) < w


def tether(x, y0, mask, K):
    """a_y = −K (y − y0) on the band, 0 elsewhere: [N], c_s²/Δ."""
    return -K * mask * (x[:, 1] - y0)


def tethered_step(config, y0, mask, K):
    """The scheme's step with the tether's kick Δt·a_t(x^n) added to v^{n−1/2} first (module docstring)."""

    def step(state, params):
        v = state.v.at[:, 1].add(params.dt * tether(state.x, y0, mask, K))
        return config.step(dataclasses.replace(state, v=v), params)

    return step


def run(profile, m, K, dt, amp, w):
    """One tethered run to T_END, every EVERY_T: t, a (v_y harmonic), and the displacement harmonics
    |Σ (y − y0) e^{ikx}|/n of the band (h) and of its untethered neighbour rows (h_nbr), cells, and the
    same of v_y (hv, hv_nbr), c_s; q = Σ_band v_y² / Σ_all |v|² of the run's own k-harmonic velocity
    (row by row: ``share``), and q_xi, the same of the displacement from the loaded lattice."""
    import jax
    import jax.numpy as jnp

    from jaxpic.diagnostics import mode_amplitude

    kw, sc = scene(profile, m, dt, amp)
    y0, mask = band(sc, kw, w)
    y0j, mj = jnp.asarray(y0), jnp.asarray(mask, jnp.float64)
    step = tethered_step(sc.config, y0j, mj, K)
    k, lx, nb = 2 * math.pi * m / kw["nx"], float(kw["nx"]), float(mask.sum())
    every = int(round(EVERY_T / dt))

    dist = jnp.abs(y0j - kw["y_int"])
    nbr = jnp.asarray((dist >= w) & (dist < w + NEIGHBOUR), jnp.float64)
    x0 = sc.state.x[:, 0]
    rows, row = np.unique(np.round(y0, 6), return_inverse=True)  # the loaded lattice rows
    n_row = jnp.asarray(np.bincount(row), jnp.float64)
    band_row = jnp.asarray(np.abs(rows - kw["y_int"]) < w, jnp.float64)

    def share(ux, uy, ph):
        """Σ_band u_y² / Σ_all |u|² of the k-harmonic of the field u, row by row: per row
        Σ u_y e^{ikx} = n_j A_j e^{−iφ}/2, so Σ_row u_y² = 2|·|²/n_j, the same factor in both sums."""
        cy = jax.ops.segment_sum(uy * ph, row, rows.size)
        cx = jax.ops.segment_sum(ux * ph, row, rows.size)
        return jnp.sum(band_row * jnp.abs(cy) ** 2 / n_row) / jnp.sum((jnp.abs(cy) ** 2 + jnp.abs(cx) ** 2) / n_row)

    def record(s):
        d = s.x[:, 1] - y0j
        dx = jnp.mod(s.x[:, 0] - x0 + 0.5 * lx, lx) - 0.5 * lx
        ph = jnp.exp(1j * k * s.x[:, 0])
        h = lambda u, sel: jnp.abs(jnp.sum(sel * u * ph)) / jnp.sum(sel)  # noqa: E731
        return jnp.stack([s.t, mode_amplitude(s, m, lx), h(d, mj), h(d, nbr), share(dx, d, ph),
                          h(s.v[:, 1], mj), h(s.v[:, 1], nbr), share(s.v[:, 0], s.v[:, 1], ph)])

    @jax.jit
    def go(state, params):
        def body(s, _):
            s = jax.lax.fori_loop(0, every, lambda _, q: step(q, params), s)
            return s, record(s)

        return jax.lax.scan(body, state, None, length=int(round(T_END / EVERY_T)))

    t0 = time.perf_counter()
    _, out = go(sc.state, sc.params)
    out = np.concatenate([np.asarray(record(sc.state))[None], np.asarray(out)])
    return dict(t=out[:, 0], a=out[:, 1], h=out[:, 2], h_nbr=out[:, 3], q_xi=out[:, 4], hv=out[:, 5],
                hv_nbr=out[:, 6], q=out[:, 7], wall_s=np.array(time.perf_counter() - t0))


def cached(cache, profile, m, K, dt, amp, w=BAND_W):
    key = dict(profile=profile, m=m, K=K, dt=dt, amp=amp, band=w, t_end=T_END, every=EVERY_T, shape=SHAPE)
    f = cache / (hashlib.md5(json.dumps(key, sort_keys=True).encode()).hexdigest() + ".npz")
    if not f.exists():
        np.savez(f, **run(profile, m, K, dt, amp, w))
    return dict(np.load(f))


def theory(profile, m, w=BAND_W):
    """Per unit K: Δγ²_B (first order, band weights), Δγ²_B on the grid-view mode, A's first-order
    slope, the sharp estimate; and γ²(σ = 0), n_s, the band rows, and a function for A's secant."""
    from jaxpic.diagnostics import deposited_density_profile
    from jaxpic.theory import TabulatedProfile, diffuse_compressible

    kw, sc = scene(profile, m, 0.05)
    y0, mask = band(sc, kw, w)
    lx, ly, k = float(kw["nx"]), float(kw["ny"]), 2 * math.pi * m / kw["nx"]
    n_s = float(mask.sum()) / lx
    yb = np.sort(y0[mask])
    cdf = lambda q: np.searchsorted(yb, q) / yb.size  # noqa: E731  (the band's share below q)
    y = np.linspace(0.0, ly, int(round(ly / sf.TABLE_STEP)) + 1)
    rho = np.asarray(deposited_density_profile(np.asarray(sc.state.x)[:, 1], y, lx, ly, SHAPE), np.float64)
    rho0 = 0.5 * (sf.RHO1 + sf.RHO2)
    th = dict(pm_top=kw["pm_top"], gamma=sf.GAMMA, rho0=rho0, p0=rho0 / sf.GAMMA)

    def md(prof, sigma=0.0):
        return diffuse_compressible(k, kw["g"], prof, ly, sigma=sigma, **th)

    dep = TabulatedProfile(y, rho)
    node = int(round(1.0 / sf.TABLE_STEP))
    grid = TabulatedProfile(y[::node], sf.smoothed(y, rho, SHAPE)[::node])
    m0, mg = md(dep), md(grid)
    jump = rho[-1] - rho[0]
    dist = np.abs(y0 - kw["y_int"])
    nbr = (dist >= w) & (dist < w + NEIGHBOUR)
    xi = lambda sel: float(np.mean(np.interp(y0[sel], m0.y, m0.xi_y)))  # noqa: E731
    rows, counts = np.unique(np.round(yb, 4), return_counts=True)
    return dict(k=k, n_s=n_s, band_rows=[[float(a), int(b)] for a, b in zip(rows, counts)],
                gamma2_0=m0.interface_gamma2, band_over_nbr=xi(mask) / xi(nbr), gamma2_grid=mg.interface_gamma2,
                per_K=dict(B=n_s * tgp.first_order_slope(m0, cdf) / k**2,
                           B_grid=n_s * tgp.first_order_slope(mg, cdf) / k**2,
                           A_first_order=n_s * tgp.first_order_slope(m0, lambda q: (np.interp(q, y, rho) - rho[0]) / jump) / k**2,
                           sharp=k * n_s / (sf.RHO1 + sf.RHO2)),
                secant_A=lambda K: m0.interface_gamma2 - md(dep, sigma=K * n_s / k**2).interface_gamma2)


def static_check(profile, m, K, w=BAND_W):
    """n_s from the wrapper's own force on the band displaced by DELTA cos(kx): −f_k/(K δ)."""
    import jax.numpy as jnp

    kw, sc = scene(profile, m, 0.05)
    y0, mask = band(sc, kw, w)
    x = np.asarray(sc.state.x).copy()
    k = 2 * math.pi * m / kw["nx"]
    x[mask, 1] += DELTA * np.cos(k * x[mask, 0])
    a = np.asarray(tether(jnp.asarray(x), jnp.asarray(y0), jnp.asarray(mask, jnp.float64), K))
    f_k = 2.0 / kw["nx"] * float(np.sum(a * np.cos(k * x[:, 0])))
    return dict(n_s_force=-f_k / (K * DELTA), n_s_count=float(mask.sum()) / kw["nx"], f_k=f_k)


def fit_rate(t, a, window):
    """One line through ln|a| over ``window``: its slope, and the range of its 5-unit slopes (every 2.5)."""
    sel = (t >= window[0] - 1e-9) & (t <= window[1] + 1e-9)
    rate = float(np.polyfit(t[sel], np.log(np.abs(a[sel])), 1)[0])
    sl = [v for _, v in sf.slopes(t[sel], a[sel], 5.0)]
    return rate, float(max(sl) - min(sl))


def measured(r0, r, window):
    """Late rates of a (K = 0 and K), Δγ² = γ0² − γK², its ± (half the range of the 5-unit slopes of
    ln(a_K/a_0), times γ0 + γK: the seed's common transient cancels in the ratio), and the band's
    own Δγ² (its displacement harmonic h)."""
    t = r["t"][1:]
    g0, _ = fit_rate(t, r0["a"][1:], window)
    g, sp = fit_rate(t, r["a"][1:], window)
    _, sp_ratio = fit_rate(t, r["a"][1:] / r0["a"][1:], window)
    h0, _ = fit_rate(t, r0["h"][1:], window)
    h, _ = fit_rate(t, r["h"][1:], window)
    sel = (t >= window[0]) & (t <= window[1])
    return dict(late=g, spread=sp, d=g0**2 - g**2, d_err=0.5 * sp_ratio * (g0 + g), late_h=h, d_h=h0**2 - h**2,
                band_over_nbr=float(np.mean(r["h"][1:][sel] / r["h_nbr"][1:][sel])),
                band_over_nbr_v=float(np.mean(r["hv"][1:][sel] / r["hv_nbr"][1:][sel])),
                q_xi=float(np.mean(r["q_xi"][1:][sel])),
                q=float(np.mean(r["q"][1:][sel])), q_range=float(np.ptp(r["q"][1:][sel])))


def choose_K(th, gamma2_meas0):
    """K_m: Δγ²_B = TARGET γ²(K = 0) measured, rounded to 2 significant figures."""
    return float(f"{TARGET * gamma2_meas0 / th['per_K']['B']:.2g}")


def analyse(cache, amp, Ks=None, w=BAND_W, profiles=PROFILES):
    """The rows at seed ``amp``; K_m chosen here (``choose_K``) unless given as ``Ks[(profile, m)]``."""
    out = []
    for profile in profiles:
        for m in MODES:
            th = theory(profile, m, w)
            r0 = cached(cache, profile, m, 0.0, 0.05, amp, w)
            g0, _ = fit_rate(r0["t"][1:], r0["a"][1:], LATE)
            K = choose_K(th, g0**2) if Ks is None else Ks[(profile, m)]
            row = dict(profile=profile, m=m, k=th["k"], n_s=th["n_s"], band_rows=th["band_rows"], K=K,
                       gamma_theory=math.sqrt(th["gamma2_0"]), gamma_grid_view=math.sqrt(th["gamma2_grid"]),
                       F=g0**2 / th["gamma2_0"], filter=sf.filter_factor(th["k"], SHAPE), per_K=th["per_K"],
                       band_over_nbr_theory=th["band_over_nbr"], static=static_check(profile, m, K, w), runs={})
            for name, q in FRACTIONS.items():
                r = cached(cache, profile, m, q * K, 0.05, amp, w)
                run_ = dict(K=q * K, slopes=sf.slopes(r["t"][1:], r["a"][1:], 10.0), wall_s=float(r["wall_s"]))
                for wname, win in (("late", LATE), ("late2", LATE2)):
                    run_[wname] = measured(r0, r, win)
                    if q > 0:
                        run_[wname]["R"] = run_[wname]["d"] / (q * K * th["per_K"]["B"])
                if q > 0:
                    run_["theory"] = {n: v * q * K for n, v in th["per_K"].items()}
                    run_["d_A_secant"] = th["secant_A"](q * K)
                row["runs"][name] = run_
                print(profile, m, name, q * K, {n: {a: round(b, 5) for a, b in run_[n].items()} for n in ("late", "late2")},
                      round(run_["wall_s"], 1), flush=True)
            K_fit = np.array([row["runs"][n]["K"] for n in FRACTIONS if FRACTIONS[n] > 0])
            for wname in ("late", "late2"):
                d = np.array([row["runs"][n][wname]["d"] for n in FRACTIONS if FRACTIONS[n] > 0])
                a, b = np.linalg.lstsq(np.stack([K_fit, K_fit**2], 1), d, rcond=None)[0]  # Δγ² = aK + bK²
                row[f"R0_{wname}"] = float(a / th["per_K"]["B"])
            for wname in ("late", "late2"):  # the run's own mode: first order K q(0), and ∫_0^K q dK (trapezoids)
                Kq = np.array([row["runs"][n]["K"] for n in FRACTIONS])
                q = np.array([row["runs"][n][wname]["q"] for n in FRACTIONS])
                cum = np.concatenate([[0.0], np.cumsum(0.5 * (q[1:] + q[:-1]) * np.diff(Kq))])
                d = np.array([row["runs"][n][wname]["d"] for n in FRACTIONS])
                row[f"mode_{wname}"] = dict(q=q.tolist(), q0_over_B=float(q[0] / th["per_K"]["B"]),
                                            R_first=(d[1:] / (Kq[1:] * q[0])).tolist(), R_int=(d[1:] / cum[1:]).tolist())
            row["theory_curvature_A"] = th["secant_A"](K) / (K * th["per_K"]["A_first_order"])
            if (profile, m) == (DT_CHECK["profile"], DT_CHECK["m"]) and amp == AMPLITUDES[0] and w == BAND_W:
                c0, cK = (cached(cache, profile, m, q, DT_CHECK["dt"], amp) for q in (0.0, K))
                row["dt_check"] = dict(dt=DT_CHECK["dt"], **{w: measured(c0, cK, win) for w, win in (("late", LATE), ("late2", LATE2))})
                print("dt check", row["dt_check"], flush=True)
            out.append(row)
    return out


def write_md(res, path):
    e = lambda v: f"{v * 1e4:.2f}"  # noqa: E731
    fr = [n for n in FRACTIONS if FRACTIONS[n] > 0]
    L = ["# A direct force's Δγ²: is it filtered?", "",
         "Generated by `python benchmarks/direct_force_slope.py` (see its docstring). 32², TSC, ρ 4.6188 | 10.392, "
         f"g 0.1, pm_top 6, dt 0.05, grid only; tether a_y = −K (y − y0) on |y0 − 16| < w (the section says w); Δγ² in 1e-4; "
         "R = Δγ²_meas / Δγ²_B (first-order theory on ρ_dep's σ = 0 eigenmode, no filter); F = (late/theory)² of the "
         "K = 0 run; S = sinc³(kΔ/2); R_0: R of the K → 0 slope (least squares Δγ² = aK + bK² over K/4, K/2, K).", ""]
    for label, rows in res.items():
        L += [f"## {label}", ""]
        for wname, w in (("late", LATE), ("late2", LATE2)):
            L += [f"**Window t = {w[0]:g}–{w[1]:g}:**", "",
                  "| profile | m | K | γ(K = 0) | F | S² | Δγ²_B per K | Δγ² meas: " + ", ".join(fr) + " | R: " + ", ".join(fr)
                  + " | R_0 | band's own Δγ² at K / v_y's |", "|---|---|---|---|---|---|---|---|---|---|---|"]
            for r in rows:
                u = r["runs"]
                L.append(f"| {r['profile']} | {r['m']} | {r['K']:g} | {u['0'][wname]['late']:.5f} | {r['F']:.3f} | "
                         f"{r['filter'] ** 2:.3f} | {r['per_K']['B']:.4f} | "
                         + ", ".join(f"{e(u[n][wname]['d'])} ± {e(u[n][wname]['d_err'])}" for n in fr) + " | "
                         + ", ".join(f"{u[n][wname]['R']:.3f}" for n in fr) + f" | {r['R0_' + wname]:.3f} | "
                         f"{u['K'][wname]['d_h'] / u['K'][wname]['d']:.2f} |")
            L.append("")
        L += ["**The runs' own mode** (q = Σ_band v_y² / Σ_all |v|² of each run's k-harmonic velocity, row by row, "
              "mean over the window; first order Δγ² = K q(K = 0); to all orders, if the linear system is "
              "self-adjoint, dΔγ²/dK = q(K), so Δγ² = ∫_0^K q dK, trapezoids over 0, K/4, K/2, K):", "",
              "| profile | m | window | q at K 0, K/4, K/2, K | q(0) / Δγ²_B per K | Δγ²_meas / K q(0): " + ", ".join(fr)
              + " | Δγ²_meas / ∫q dK: " + ", ".join(fr) + " |", "|---|---|---|---|---|---|---|"]
        for r in rows:
            for wname, w in (("late", LATE), ("late2", LATE2)):
                md_ = r[f"mode_{wname}"]
                L.append(f"| {r['profile']} | {r['m']} | {w[0]:g}–{w[1]:g} | " + ", ".join(f"{v:.4f}" for v in md_["q"])
                         + f" | {md_['q0_over_B']:.3f} | " + ", ".join(f"{v:.3f}" for v in md_["R_first"]) + " | "
                         + ", ".join(f"{v:.3f}" for v in md_["R_int"]) + " |")
        L += ["", "**Theory per unit K** (Δγ²/K, (c_s/Δ)² per (c_s/Δ)²: B on ρ_dep's mode; B on the grid view's mode; "
              "A first order; the sharp k n_s/(ρ1 + ρ2); A's secant at K over A first order), n_s (count; the static "
              "force check), band rows (y0: particles):", ""]
        for r in rows:
            p = r["per_K"]
            L.append(f"* {r['profile']} m = {r['m']}: {p['B']:.4f}; {p['B_grid']:.4f}; {p['A_first_order']:.4f}; {p['sharp']:.4f}; "
                     f"{r['theory_curvature_A']:.4f}; n_s {r['n_s']:.3f}; {r['static']['n_s_force']:.6f}; rows "
                     + ", ".join(f"{a:.3f}: {b}" for a, b in r["band_rows"]))
        L += ["", "**Band over its neighbours** (the displacement harmonic of the tethered rows over that of the untethered "
              f"rows w ≤ |y0 − 16| < w + {NEIGHBOUR:g}, mean over t = {LATE[0]:g}–{LATE[1]:g}, of v_y; of the "
              "displacement from the loaded lattice in brackets; the theory's "
              "σ = 0 mode's ratio at the same rows):", ""]
        for r in rows:
            u = r["runs"]
            L.append(f"* {r['profile']} m = {r['m']}: theory {r['band_over_nbr_theory']:.3f}; runs K 0 … K: "
                     + ", ".join(f"{u[n]['late']['band_over_nbr_v']:.3f} ({u[n]['late']['band_over_nbr']:.3f})" for n in FRACTIONS))
        for r in rows:
            if "dt_check" in r:
                c = r["dt_check"]
                L += ["", f"**dt check** ({r['profile']}, m = {r['m']}, K = {r['K']:g}): Δγ² at dt 0.05 / {c['dt']:g}: "
                      + "; ".join(f"t {w[0]:g}–{w[1]:g}: {e(r['runs']['K'][n]['d'])} / {e(c[n]['d'])}"
                                  for n, w in (("late", LATE), ("late2", LATE2)))]
        L += ["", "10-unit slopes of ln a (v_y harmonic; t_mid: " + " / ".join(FRACTIONS) + "):", ""]
        for r in rows:
            u = r["runs"]
            L.append(f"* {r['profile']} m = {r['m']}: " + "; ".join(
                f"{z[0][0]:.0f}: " + "/".join(f"{q[1]:.4f}" for q in z) for z in zip(*(u[n]["slopes"] for n in FRACTIONS))))
    path.write_text("\n".join(L) + "\n")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cache", type=pathlib.Path, default=pathlib.Path("/tmp/direct_force_slope"))
    args = ap.parse_args()
    args.cache.mkdir(parents=True, exist_ok=True)
    label = lambda amp, w: f"Seed {amp:g} c_s, band |y0 − 16| < {w:g}"  # noqa: E731
    first = analyse(args.cache, AMPLITUDES[0])
    Ks = {(r["profile"], r["m"]): r["K"] for r in first}
    res = {label(AMPLITUDES[0], BAND_W): first}
    for amp in AMPLITUDES[1:]:
        res[label(amp, BAND_W)] = analyse(args.cache, amp, Ks)
    res[label(WIDE["amp"], WIDE["w"]) + ", hex only"] = analyse(args.cache, WIDE["amp"], w=WIDE["w"], profiles=WIDE["profiles"])
    OUT.mkdir(exist_ok=True)
    (OUT / "direct_force_slope.json").write_text(json.dumps(dict(command="python benchmarks/direct_force_slope.py", sets=[
        dict(label=a, rows=r) for a, r in res.items()]), indent=1))
    write_md(res, OUT / "direct_force_slope.md")
    print((OUT / "direct_force_slope.md").read_text())


if __name__ == "__main__":
    main()
