"""Route (c) on the thermal liquid: a capillary wave held by the quiet-hex law's pair force alone (issue 16).

The law is ``quiet_hex.LAW`` (``cubic`` r_eq 1.0, A 0.05, χ 2 or 0, direct coupling, balanced
start), TSC, float64, dt 0.05, on the RT scene's hex layout (``rayleigh_taylor(**quiet_hex.kw)``):
light ρ1 = 4.6188 (hex j = 2) below heavy ρ2 = 10.392 (j = 3), y_size 0.5, ny = 16 (walls at 0
and 16, interface at 8: kh = 3.1 and 6.3 for nx 16 and 8), x periodic, no CSF. Gravity is
g = 10⁻⁶ (the scene needs g ≠ 0; its buoyancy term is 10⁻³ of the wave's ω² and is kept in the
theory), so the interface is held only by the pair force and by the grid's B_z and gas pressure,
which carry the density step. χ 2 labels the loaded fluids; χ 0 has no labels and is the
reference (its virial σ is −0.008: no restoring force expected); ``none`` (no pair force: a
collisionless thermal gas on the same B_z) tells the grid's part from the like pairs'.

* **Melt**: Gaussian velocities at temperature T (per component, c_s²), then ``T_EQ`` units of the
  scene's step with ``thermal_drop.thermostat`` every ``EVERY`` steps (each 2-cell square's mean
  velocity removed, rescaled to T in each 4-cell square).
* **Seed**: the divergence-free eigenmode velocity of the m = 1 interface mode
  (``scenes.surface_tension.eigenmode_velocity`` with ξ_y of ``theory.surface_tension.capillary_wave``
  at σ = ``SIGMA_GUESS``), V0 = h0 ω_guess at the particles: the interface would reach h0 (cells)
  a quarter period on at σ = ``SIGMA_GUESS`` without damping. Each draw runs +h0 and −h0 from
  the same melted state; the signal is half their difference, so the thermal noise they share
  cancels while it is linear.
* **Wave**: ``t_run`` units; every ``SNAP`` steps (1 unit) the signals below. Without a thermostat
  (``off``) the liquid heats ×10 by t = 100 and ×900 by t = 800, with or without labels, so the
  runs use ``flow``: every ``CHUNK`` steps (5 units; ``flowN``: every N steps) each 2-cell square's
  mean velocity is *kept* and only the velocities about it are rescaled to T per 4-cell square
  (the wave's flow, smooth over 2 cells, and each square's momentum stay; the heat goes).
* **Signals**: (i) the interface height per 1-cell column from the labels' volume fraction,
  h(x) = y_a + Σ_bins φ_lower Δy over 1 × 1-cell bins of |y − y_int| < ``WINDOW``, φ_lower =
  (n_l/ρ1)/(n_l/ρ1 + n_u/ρ2) (exact for a sharp step inside a bin), projected on cos(k_m x) and
  sin(k_m x), m = 1…nx/4: h_m = (2/nx) Σ_j h_j cos(k_m x_j); (ii) the mode's velocity
  V = Σ_p v_y ξ_y(y_p) cos(kx_p)/Σ_p ξ_y² cos²(kx_p) (the interface-weighted v_y cos(kx), in units
  of V0); (iii) the temperature about the 2-cell squares' flow, per fluid, and the flow's energy.
* **Fits**: h_1(t) to the damped oscillator from h = 0, h' = a (``oscillator``: a e^{−λt}
  sin(ω_d t)/ω_d, sinh where overdamped) and V/V0 to its derivative, for λ and ω0² = ω_d² + λ²;
  σ_c = (ω0²/μ + g) [ρ]/k² (``theory.surface_tension.sigma_from_frequency``, μ of the tanh layer
  between the walls at y_size 0.5, and at 0.25 and sharp to show what the profile does). A
  second reading without a fit (``landmarks``): ω_d from the first zero crossing, λ from the
  peak time. Errors: the fits' covariance, and the spread of the draws' σ_c. The labels' σ is
  σ_c(χ 2) − σ_c(χ 0).

Units: cells Δ, c_s, Δ/c_s; T in c_s²; σ in (particles/cell) c_s² Δ.

Usage: ``python benchmarks/thermal_capillary.py [--runs NX:CHI:H0:T_RUN:THERMO:RNG[:T] ...] [--temp 3e-4]
[--cache DIR]``; writes ``benchmarks/results/thermal_capillary.{md,json,png}``. Runs cached (``.npz``).
On two shared cores (load 4–9) one 800-unit run of nx 16 (1920 particles) took 100–200 s, the
default set (49 runs) about 80 min uncached.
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
import direct_swings  # noqa: E402,F401  (sets jax_enable_x64)
import quiet_hex as qh  # noqa: E402
import thermal_drop as td  # noqa: E402

OUT = pathlib.Path(__file__).parent / "results"
NY, G, Y_SIZE = 16, 1e-6, 0.5
EVERY, T_EQ, SNAP, CHUNK, WINDOW, SMOOTH = 10, 20.0, 20, 100, 5.0, 11.0
PATCH, HOT = 2.0, 4.0
SIGMA_GUESS = 0.046  # route (a)'s labels' σ at T 3e-4 (thermal_tension.md)
ROUTES = {"a (virial)": {3e-4: (0.0456, 0.0014), 1e-3: (0.0492, 0.0030)},
          "d (RT growth)": {3e-4: (0.0545, 0.0039), 1e-3: (0.0392, 0.0061)}}  # thermal_tension.md
DEFAULT_RUNS = ["16:2:1.0:800:flow:0", "16:2:-1.0:800:flow:0", "8:2:1.0:400:flow:0", "8:2:-1.0:400:flow:0",
                "16:2:1.0:800:flow:1", "16:2:-1.0:800:flow:1", "8:2:1.0:400:flow:1", "8:2:-1.0:400:flow:1",
                "16:2:1.0:800:flow:2", "16:2:-1.0:800:flow:2", "8:2:1.0:400:flow:2", "8:2:-1.0:400:flow:2",
                "16:0:1.0:400:flow:0", "16:0:-1.0:400:flow:0", "8:0:1.0:300:flow:0", "8:0:-1.0:300:flow:0",
                "16:0:1.0:400:flow:1", "16:0:-1.0:400:flow:1", "8:0:1.0:300:flow:1", "8:0:-1.0:300:flow:1",
                "16:0:1.0:400:flow:2", "16:0:-1.0:400:flow:2", "8:0:1.0:300:flow:2", "8:0:-1.0:300:flow:2",
                "16:2:0.5:800:flow:0", "16:2:-0.5:800:flow:0", "16:2:1.0:400:flow20:0", "16:2:-1.0:400:flow20:0",
                "16:none:1.0:400:flow:0", "16:none:-1.0:400:flow:0", "8:none:1.0:300:flow:0",
                "8:none:-1.0:300:flow:0", "16:2:1.0:800:flow:0:1e-3", "16:2:-1.0:800:flow:0:1e-3",
                "8:2:1.0:400:flow:0:1e-3", "8:2:-1.0:400:flow:0:1e-3", "16:2:1.0:800:flow:1:1e-3",
                "16:2:-1.0:800:flow:1:1e-3", "8:2:1.0:400:flow:1:1e-3", "8:2:-1.0:400:flow:1:1e-3",
                "16:0:1.0:400:flow:0:1e-3", "16:0:-1.0:400:flow:0:1e-3", "8:0:1.0:300:flow:0:1e-3",
                "8:0:-1.0:300:flow:0:1e-3", "16:0:1.0:400:flow:1:1e-3", "16:0:-1.0:400:flow:1:1e-3",
                "8:0:1.0:300:flow:1:1e-3", "8:0:-1.0:300:flow:1:1e-3",
                "16:2:0.5:800:off:0"]


def scene(nx, chi, pressure_filter="none"):
    """The scene with the law at χ = ``chi``, or without a pair force (``chi`` None), and the
    gas pressure filtered as ``pressure_filter`` says (docs/sweeps-and-fits.md #liquid-heating)."""
    from jaxpic.scenes import rayleigh_taylor

    over = dict(nx=nx, ny=NY, y_int=NY / 2, g=G, mode=1, amplitude=0.0, pressure_filter=pressure_filter)
    return rayleigh_taylor(**qh.kw(over if chi is None else dict(over, sr_cross=chi), law=chi is not None))


def chi_name(chi):
    """χ for the tables: a number, or ``none`` without a pair force."""
    return "none" if chi is None else f"{chi:g}"


def wave_theory(nx, sigma=SIGMA_GUESS, y_size=Y_SIZE):
    """k, μ, [ρ], ω at ``sigma`` and the mode ξ_y of the scene's tanh layer (incompressible)."""
    from jaxpic.theory import surface_tension as stt

    k = 2 * math.pi / nx
    w = stt.capillary_wave(k, sigma, qh.RHO1, qh.RHO2, NY / 2, y_size, float(NY), g=G)
    return dict(k=k, mu=w.mu, jump=qh.RHO2 - qh.RHO1, omega=w.frequency, y=w.y, xi_y=w.xi_y)


def squares(x, size):
    """Index of each particle's ``size``-cell square."""
    k = np.floor(x[:, 0] / size).astype(int) * 100000 + np.floor(x[:, 1] / size).astype(int)
    return np.unique(k, return_inverse=True)[1]


def patch_split(v, x):
    """v's ``PATCH``-cell squares' mean (the flow) at each particle, and v about it."""
    k = squares(x, PATCH)
    cnt = np.bincount(k)
    mean = np.stack([(np.bincount(k, v[:, c]) / cnt)[k] for c in range(2)], 1)
    return mean, v - mean


def keep_flow_rescale(v, x, T):
    """v with each ``PATCH``-cell square's mean kept and the velocities about it rescaled to T
    (per component) in each ``HOT``-cell square: a thermostat that leaves flows longer than a
    patch, and each patch's momentum, as they are."""
    mean, dv = patch_split(np.array(v, np.float64), x)
    k = squares(x, HOT)
    t_now = 0.5 * np.bincount(k, np.sum(dv**2, axis=1)) / np.bincount(k)
    return mean + dv * np.sqrt(T / np.where(t_now > 0, t_now, T))[k][:, None]


def heights(x, lower, nx):
    """h_j per 1-cell column (volume fraction of the lower fluid summed over 1-cell bins of
    |y − y_int| < WINDOW) and the number of empty bins (set to φ = ½)."""
    ya = NY / 2 - WINDOW
    ex, ey = np.arange(nx + 1.0), ya + np.arange(2 * WINDOW + 1.0)
    nl = np.histogram2d(x[lower, 0], x[lower, 1], (ex, ey))[0] / qh.RHO1
    nu = np.histogram2d(x[~lower, 0], x[~lower, 1], (ex, ey))[0] / qh.RHO2
    tot = nl + nu
    phi = np.where(tot > 0, nl / np.where(tot > 0, tot, 1.0), 0.5)
    return ya + phi.sum(axis=1), int(np.sum(tot == 0))


def signals(x, v, lower, nx, wt):
    k = wt["k"]
    h, empty = heights(x, lower, nx)
    xj = np.arange(nx) + 0.5
    out = dict(h_mean=float(h.mean()), empty=empty)
    for m in range(1, nx // 4 + 1):
        out[f"hc{m}"] = float(2 / nx * np.sum(h * np.cos(m * k * xj)))
        out[f"hs{m}"] = float(2 / nx * np.sum(h * np.sin(m * k * xj)))
    xi = np.interp(x[:, 1], wt["y"], wt["xi_y"])
    c, s = np.cos(k * x[:, 0]), np.sin(k * x[:, 0])
    out["Vc"] = float(np.sum(v[:, 1] * xi * c) / np.sum((xi * c) ** 2))
    out["Vs"] = float(np.sum(v[:, 1] * xi * s) / np.sum((xi * s) ** 2))
    flow, dv = patch_split(v, x)
    out["T_lower"] = 0.5 * float(np.mean(np.sum(dv[lower] ** 2, axis=1)))  # about the 2-cell squares' flow
    out["T_upper"] = 0.5 * float(np.mean(np.sum(dv[~lower] ** 2, axis=1)))
    out["E_flow"] = 0.5 * float(np.mean(np.sum(flow**2, axis=1)))  # the flow's kinetic energy per particle
    yl = x[lower, 1] - NY / 2
    out["lower_above_1"] = float(np.mean(yl > 1.0))  # lower-fluid particles > 1 cell above y_int
    return out


def thermostat_interval(thermo):
    """Steps between the wave's thermostat calls: ``off`` (none: ``CHUNK``-step runs), ``flow`` (every
    ``CHUNK`` steps) or ``flowN`` (every N steps, a multiple of ``SNAP``)."""
    n = CHUNK if thermo in ("off", "flow") else int(thermo[4:]) if thermo[4:].isdigit() and thermo.startswith("flow") else 0
    if n <= 0 or n % SNAP:
        raise ValueError(f"thermostat must be off, flow or flowN with N a multiple of {SNAP}; got {thermo!r}.")
    return n


def _file(cache, key):
    return cache / (hashlib.md5(json.dumps(key, sort_keys=True).encode()).hexdigest() + ".npz")


def run(cache, nx, chi, h0, t_run, thermo, rng_seed, T, pressure_filter="none"):
    """Melt, seed and run one wave; the signal series (dicts every unit) and run facts."""
    import jax.numpy as jnp

    import jaxpic
    from jaxpic.scenes.surface_tension import eigenmode_velocity

    key = dict(kind="wave", nx=nx, chi=chi, h0=h0, t_run=t_run, thermo=thermo, rng=rng_seed, T=T, t_eq=T_EQ, v=1)
    if pressure_filter != "none":
        key["pressure_filter"] = pressure_filter
    f = _file(cache, key)
    if f.exists():
        return json.loads(str(np.load(f)["res"]))
    sc = scene(nx, chi, pressure_filter)
    st = sc.state
    x0 = np.asarray(st.x, np.float64)
    lower = x0[:, 1] < NY / 2
    rng = np.random.default_rng(rng_seed)
    st = dataclasses.replace(st, v=jnp.asarray(td.thermostat(rng.normal(0, math.sqrt(T), x0.shape), T, x0), st.v.dtype))
    dt = float(sc.params.dt)
    t0 = time.time()
    for _ in range(int(round(T_EQ / dt)) // EVERY):
        st = jaxpic.simulate(dataclasses.replace(sc, state=st), EVERY, save_every=EVERY, progress=False).state
        st = dataclasses.replace(st, v=jnp.asarray(td.thermostat(np.asarray(st.v), T, np.asarray(st.x)), st.v.dtype))
    wt = wave_theory(nx)
    v0 = h0 * wt["omega"]
    x = np.asarray(st.x, np.float64)
    vx, vy = eigenmode_velocity(x[:, 0], x[:, 1], k=wt["k"], amplitude=v0, y_mode=wt["y"], xi_y=wt["xi_y"])
    v = np.asarray(st.v, np.float64) + np.stack([vx, vy], 1)
    st = dataclasses.replace(st, v=jnp.asarray(v, st.v.dtype), t=jnp.asarray(0.0, st.t.dtype))
    series = [dict(t=0.0, **signals(x, v, lower, nx, wt))]
    chunk = thermostat_interval(thermo)
    n_chunks = int(round(t_run / dt)) // chunk
    for i in range(n_chunks):
        res = jaxpic.simulate(dataclasses.replace(sc, state=st), chunk, save_every=SNAP, snapshot_every=SNAP,
                              progress=False)
        for q in res.snapshots[-(chunk // SNAP):]:
            series.append(dict(t=float(q["t"]), **signals(np.asarray(q["positions"], np.float64),
                                                          np.asarray(q["velocities"], np.float64), lower, nx, wt)))
        st = res.state
        if thermo != "off":
            st = dataclasses.replace(st, v=jnp.asarray(keep_flow_rescale(np.asarray(st.v), np.asarray(st.x), T), st.v.dtype))
        if i % (2000 // chunk) == 2000 // chunk - 1:
            s = series[-1]
            print(f"  nx {nx} chi {chi} h0 {h0} {thermo} rng {rng_seed} t {s['t']:.0f} {time.time() - t0:.0f}s "
                  f"h1 {s['hc1']:+.3f} V {s['Vc'] / v0:+.2f} T {s['T_lower']:.2e} {s['T_upper']:.2e}", flush=True)
    if st.species is not None and not np.array_equal(np.asarray(st.species) > 0.5, ~lower):
        raise RuntimeError("the particles' order changed: the loaded labels no longer name them")
    out = dict(key, n_particles=len(x0), v0=v0, omega_guess=wt["omega"], wall_s=time.time() - t0, series=series)
    np.savez(f, res=json.dumps(out))
    return out


def oscillator(t, a, lam, D):
    """a e^{−λt} sin(√D t)/√D, D = ω0² − λ²: h of the damped oscillator h'' + 2λh' + ω0²h = 0 from
    h = 0, h' = a (sinh where D < 0, overdamped or unstable)."""
    r = np.lib.scimath.sqrt(D)
    return a * np.exp(-lam * t) * np.real(np.sin(r * t) / np.where(r == 0, 1.0, r))


def oscillator_rate(t, a, lam, D):
    """d/dt of ``oscillator``: a e^{−λt} (cos √D t − λ sin(√D t)/√D), starting at a."""
    r = np.lib.scimath.sqrt(D)
    return a * np.exp(-lam * t) * np.real(np.cos(r * t) - lam * np.sin(r * t) / np.where(r == 0, 1.0, r))


def fit_oscillator(t, y, omega, model, scale):
    """λ, ω0² = D + λ² and their standard errors (scipy ``curve_fit``, white-noise errors: they
    underrate a correlated noise), and the rms misfit over the fit's peak |y|."""
    from scipy.optimize import curve_fit

    p, cov = curve_fit(model, t, y, p0=[scale, 0.005, omega**2], maxfev=20000)
    a, lam, D = p
    J = np.array([0.0, 2 * lam, 1.0])  # ∂ω0²/∂(a, λ, D)
    fit = model(t, *p)
    return dict(a=float(a), damping=float(lam), omega0_2=float(D + lam**2), D=float(D),
                err_damping=float(math.sqrt(cov[1, 1])), err_omega0_2=float(math.sqrt(J @ cov @ J)),
                residual=float(np.std(y - fit) / np.max(np.abs(fit))))


def landmarks(t, h, smooth=SMOOTH):
    """ω_d and λ from two times of h (a running mean over ``smooth`` units first), without a fit:
    the first downward zero crossing t0 after the peak (ω_d = π/t0) and the peak t_p before it
    (tan ω_d t_p = ω_d/λ for h ∝ e^{−λt} sin ω_d t); None where h never comes back through zero."""
    n = max(1, int(round(smooth / (t[1] - t[0]))))
    hs = np.convolve(h, np.ones(n) / n, mode="same")
    hs[: n // 2], hs[len(hs) - n // 2:] = h[: n // 2], h[len(h) - n // 2:]  # the ends unsmoothed
    ip = int(np.argmax(hs))
    down = np.nonzero((hs[ip:-1] > 0) & (hs[ip + 1:] <= 0))[0]
    if len(down) == 0:
        return None
    i = ip + int(down[0])
    t0 = float(t[i] + hs[i] / (hs[i] - hs[i + 1]) * (t[i + 1] - t[i]))
    wd = math.pi / t0
    tp = float(t[int(np.argmax(hs[: i + 1]))])
    lam = wd / math.tan(wd * tp)
    return dict(t_peak=tp, t_zero=t0, frequency=wd, damping=lam, omega0_2=wd**2 + lam**2)


def sigma_of(omega0_2, nx, y_size=Y_SIZE):
    """σ = (ω0²/μ + g) [ρ]/k² (``theory.surface_tension.sigma_from_frequency`` for a signed ω0²) of
    the tanh layer of thickness ``y_size``; ``y_size=0``: the sharp interface between the walls,
    ω² = (σk³ − gk[ρ])/(ρ1 coth kh1 + ρ2 coth kh2)."""
    wt = wave_theory(nx, y_size=y_size or Y_SIZE)
    if y_size:
        return wt["jump"] * (omega0_2 / wt["mu"] + G) / wt["k"] ** 2
    k, h = wt["k"], NY / 2
    inertia = (qh.RHO1 + qh.RHO2) / math.tanh(k * h)
    return (omega0_2 * inertia + G * k * wt["jump"]) / k**3


def pair_series(runs):
    """t, h and V/V0 of one draw: (h(+h0) − h(−h0))/2 where both signs ran (the thermal noise of
    the shared start cancels while it is linear), else the one run's h·sign(h0)."""
    t = np.array([q["t"] for q in runs[0]["series"]])
    hs = [np.sign(r["h0"]) * np.array([q["hc1"] for q in r["series"]]) for r in runs]
    vs = [np.array([q["Vc"] for q in r["series"]]) / r["v0"] for r in runs]
    n = min(len(h) for h in hs)
    return t[:n], np.mean([h[:n] for h in hs], axis=0), np.mean([v[:n] for v in vs], axis=0), len(runs)


def fits(t, h, V, nx, h0):
    wt = wave_theory(nx)
    out = {}
    for name, y, model, scale in (("h", h, oscillator, abs(h0) * wt["omega"]), ("V", V, oscillator_rate, 1.0)):
        try:
            q = fit_oscillator(t, y, wt["omega"], model, scale)
        except RuntimeError as err:  # no convergence: said so in the table
            out[name] = dict(error=str(err))
            continue
        q["sigma"] = sigma_of(q["omega0_2"], nx)
        q["err_sigma"] = abs(sigma_of(q["omega0_2"] + q["err_omega0_2"], nx) - q["sigma"])
        q["sigma_y_size_0.25"] = sigma_of(q["omega0_2"], nx, 0.25)
        q["sigma_sharp"] = sigma_of(q["omega0_2"], nx, 0.0)
        q["sigma_omega_d"] = sigma_of(q["D"], nx)  # ω_d alone: the damping's shift left out
        out[name] = q
    q = landmarks(t, h)
    if q is not None:
        q["sigma"] = sigma_of(q["omega0_2"], nx)
    out["landmarks"] = q
    return out


def run_facts(r):
    s = r["series"]
    h = np.array([q["hc1"] for q in s])
    return dict(nx=r["nx"], chi=r["chi"], h0=r["h0"], thermo=r["thermo"], rng=r["rng"], T=r["T"], t_run=r["t_run"],
                n_particles=r["n_particles"], wall_s=r["wall_s"], h_max=float(h.max()), h_min=float(h.min()),
                h_rms_sin=float(np.sqrt(np.mean(np.array([q["hs1"] for q in s]) ** 2))),
                T_lower=float(np.mean([q["T_lower"] for q in s])), T_upper=float(np.mean([q["T_upper"] for q in s])),
                T_upper_max=float(np.max([q["T_upper"] for q in s])), E_flow=float(np.mean([q.get("E_flow", np.nan) for q in s])),
                mixed_end=s[-1]["lower_above_1"], empty_max=int(max(q["empty"] for q in s)))


def ensembles(raw):
    """Per (T, nx, χ, |h0|, thermostat): each draw's pair series and fits, and the fit of their mean."""
    groups = {}
    for r in raw:
        if r["thermo"] != "off":  # the unthermostatted runs heat ×10 by t = 100: in the run facts only
            groups.setdefault((r["T"], r["nx"], r["chi"], abs(r["h0"]), r["thermo"]), {}).setdefault(r["rng"], []).append(r)
    out = []
    for (T, nx, chi, h0, thermo), draws in sorted(groups.items(), key=lambda kv: (kv[0][0], -kv[0][1], -(-1 if kv[0][2] is None else kv[0][2]), kv[0][3], kv[0][4])):
        per = []
        for rng, runs in sorted(draws.items()):
            t, h, V, n = pair_series(runs)
            per.append(dict(rng=rng, n_signs=n, t=t, h=h, V=V, fit=fits(t, h, V, nx, h0)))
        n = min(len(p["t"]) for p in per)
        t = per[0]["t"][:n]
        h, V = np.mean([p["h"][:n] for p in per], axis=0), np.mean([p["V"][:n] for p in per], axis=0)
        e = dict(T=T, nx=nx, chi=chi, h0=h0, thermo=thermo, k=wave_theory(nx)["k"], omega_guess=wave_theory(nx)["omega"],
                 draws=[dict(rng=p["rng"], n_signs=p["n_signs"], fit=p["fit"]) for p in per], mean_fit=fits(t, h, V, nx, h0),
                 t=t, h=h, V=V)
        for name in ("h", "V"):
            sg = [p["fit"][name]["sigma"] for p in per if "sigma" in p["fit"][name]]
            if len(sg) > 1:
                e[f"sigma_draws_{name}"] = (float(np.mean(sg)), float(np.std(sg, ddof=1) / math.sqrt(len(sg))), len(sg))
        out.append(e)
    return out


def labels(ens):
    """σ(χ) − σ(χ 0) of each labelled χ per (T, nx, |h0|, thermostat) and signal, from the draws'
    mean series' fits."""
    out = []
    for e in ens:
        if e["chi"] is None or e["chi"] == 0.0:
            continue
        ref = [f for f in ens if f["chi"] == 0.0 and f["T"] == e["T"] and f["nx"] == e["nx"] and f["thermo"] == e["thermo"]]
        if not ref:
            continue
        ref = min(ref, key=lambda f: abs(f["h0"] - e["h0"]))
        for name in ("h", "V"):
            a, b = e["mean_fit"][name], ref["mean_fit"][name]
            if "sigma" in a and "sigma" in b:
                da, db = e.get(f"sigma_draws_{name}"), ref.get(f"sigma_draws_{name}")
                out.append(dict(T=e["T"], nx=e["nx"], chi=e["chi"], h0=e["h0"], h0_ref=ref["h0"], thermo=e["thermo"], signal=name,
                                sigma=a["sigma"] - b["sigma"], err=math.hypot(a["err_sigma"], b["err_sigma"]),
                                err_draws=math.hypot(da[1], db[1]) if da and db else None,
                                sigma_chi2=a["sigma"], sigma_chi0=b["sigma"]))
    return out


def write_md(res, path):
    f4 = lambda q, k: f"{q[k]:+.4f}" if k in q else "—"  # noqa: E731
    L = ["# Route (c) on the thermal liquid: the quiet-hex law's capillary wave", "",
         f"Generated by `{res['command']}` (load average at start {res['loadavg']}: two shared cores, wall times loaded). "
         f"RT hex layout ρ1 4.6188 below ρ2 10.392, ny {NY}, y_int {NY // 2}, y_size {Y_SIZE}, g {G:g}, TSC, direct, `cubic` "
         f"r_eq 1.0, A 0.05, χ 2 or 0, balanced start, dt 0.05, temperature T; melted {T_EQ:g} units, then seeded with the m = 1 "
         f"eigenmode velocity V0 = h0 ω_guess (ω_guess: σ {SIGMA_GUESS}, no damping). Signals: h_1 (labels' volume fraction per "
         "column, cells) and V/V0 (v_y ξ_y cos kx); per draw (h(+h0) − h(−h0))/2 where both signs ran. Fits: the damped "
         "oscillator from h = 0, h' = a (h), or its derivative (V): λ and ω0² (ω0² = ω_d² + λ²; negative: no restoring force); "
         "σ = (ω0²/μ + g) [ρ]/k² (μ of the tanh layer at y_size 0.5, and at 0.25, and the sharp interface's). Errors: the fit's covariance (white noise: a lower "
         "bound) and, over draws, the standard error of the draws' σ.", "",
         "| T | nx | k | χ | h0 | thermostat | draws | signal | λ | ω0² (1e-4) | ω0 | Q = ω0/2λ | misfit | σ_c mean series | "
         "y_size 0.25, sharp | from ω_d² alone | σ_c per draw | σ_c draws mean ± s.e. |",
         "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for e in res["ensembles"]:
        for name in ("h", "V"):
            q = e["mean_fit"][name]
            per = ", ".join(f4(d["fit"][name], "sigma") for d in e["draws"])
            nd = "+".join(str(d["n_signs"]) for d in e["draws"])
            dm = e.get(f"sigma_draws_{name}")
            if "error" in q:
                L.append(f"| {e['T']:g} | {e['nx']} | {e['k']:.3f} | {chi_name(e['chi'])} | {e['h0']:g} | {e['thermo']} | {nd} | {name} | no fit |"
                         " | | | | | | | " + per + " | |")
                continue
            w0 = math.sqrt(q["omega0_2"]) if q["omega0_2"] > 0 else float("nan")
            L.append(f"| {e['T']:g} | {e['nx']} | {e['k']:.3f} | {chi_name(e['chi'])} | {e['h0']:g} | {e['thermo']} | {nd} | {name} | "
                     f"{q['damping']:.4f} ± {q['err_damping']:.4f} | {q['omega0_2'] * 1e4:+.2f} ± {q['err_omega0_2'] * 1e4:.2f} | "
                     f"{w0:.4f} | {w0 / (2 * q['damping']):.2f} | {q['residual']:.3f} | {q['sigma']:+.4f} ± {q['err_sigma']:.4f} | "
                     f"{q['sigma_y_size_0.25']:+.4f}, {q['sigma_sharp']:+.4f} | {q['sigma_omega_d']:+.4f} | {per} | " + (f"{dm[0]:+.4f} ± {dm[1]:.4f}" if dm else "—") + " |")
    L += ["", f"**Landmarks** (no fit; h of the draws' mean, a {SMOOTH:g}-unit running mean): peak t_p, first downward zero "
          "crossing t0 after it; ω_d = π/t0, λ = ω_d/tan(ω_d t_p), σ from ω0² = ω_d² + λ² (y_size 0.5):", "",
          "| T | nx | χ | h0 | thermostat | t_p | t0 | ω_d | λ | ω0 | σ_c |", "|---|---|---|---|---|---|---|---|---|---|---|"]
    for e in res["ensembles"]:
        q = e["mean_fit"]["landmarks"]
        L.append(f"| {e['T']:g} | {e['nx']} | {chi_name(e['chi'])} | {e['h0']:g} | {e['thermo']} | " + (
            f"{q['t_peak']:.0f} | {q['t_zero']:.0f} | {q['frequency']:.4f} | {q['damping']:.4f} | "
            f"{math.sqrt(q['omega0_2']):.4f} | {q['sigma']:+.4f} |" if q else "— | no zero crossing | | | | |"))
    L += ["", "**Labels' σ_c** = σ_c(χ) − σ_c(χ 0) (mean series; errors: the fits' in quadrature, and the draws' standard errors in quadrature), against routes (a) and (d) "
          "at χ 2 (`thermal_tension.md`):", "",
          "| T | nx | χ | h0 (χ 0's) | thermostat | signal | σ_c χ | σ_c χ 0 | labels | ± draws | route (a) | route (d) |",
          "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    rt = lambda name, T: "{:.4f} ± {:.4f}".format(*ROUTES[name][T]) if T in ROUTES[name] else "—"  # noqa: E731
    for q in res["labels"]:
        L.append(f"| {q['T']:g} | {q['nx']} | {q['chi']:g} | {q['h0']:g} ({q['h0_ref']:g}) | {q['thermo']} | {q['signal']} | {q['sigma_chi2']:+.4f} | "
                 f"{q['sigma_chi0']:+.4f} | {q['sigma']:+.4f} ± {q['err']:.4f} | "
                 + (f"{q['err_draws']:.4f}" if q["err_draws"] is not None else "—") + f" | {rt('a (virial)', q['T'])} | {rt('d (RT growth)', q['T'])} |")
    L += ["", "Run facts (h_1 extremes; rms of the unseeded sin component h_s1; mean T of the lower, upper fluid over the run "
          "and the upper's largest, about the 2-cell squares' flow; the flow's mean kinetic energy per particle; fraction of "
          "lower-fluid particles > 1 cell above y_int at the end; wall s):", "",
          "| T | nx | χ | h0 | thermostat | draw | h_1 max, min | h_s1 rms | T lower, upper (max) | E_flow | mixed | wall s |",
          "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for a in res["runs"]:
        L.append(f"| {a['T']:g} | {a['nx']} | {chi_name(a['chi'])} | {a['h0']:g} | {a['thermo']} | {a['rng']} | {a['h_max']:+.3f}, {a['h_min']:+.3f} | "
                 f"{a['h_rms_sin']:.3f} | {a['T_lower']:.2e}, {a['T_upper']:.2e} ({a['T_upper_max']:.2e}) | {a['E_flow']:.1e} | "
                 f"{a['mixed_end']:.3f} | {a['wall_s']:.0f} |")
    path.write_text("\n".join(L) + "\n")


def plot(res, ens, path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = [e for e in ens if e["thermo"] == "flow" and e["h0"] == 1.0]
    nxs = sorted({e["nx"] for e in rows}, reverse=True)
    fig, axes = plt.subplots(len(nxs), 1, figsize=(8, 3.4 * len(nxs)), squeeze=False)
    for ax, nx in zip(axes[:, 0], nxs):
        wt = wave_theory(nx)
        for e, c in zip([e for e in rows if e["nx"] == nx], plt.rcParams["axes.prop_cycle"].by_key()["color"]):
            lab = f"T {e['T']:g}, χ {chi_name(e['chi'])}, h0 {e['h0']:g}"
            ax.plot(e["t"], e["h"] / e["h0"], color=c, lw=1.4, label=lab + f" ({len(e['draws'])} draws, mean)")
            q = e["mean_fit"]["h"]
            if "a" in q:
                ax.plot(e["t"], oscillator(e["t"], q["a"], q["damping"], q["D"]) / e["h0"], color=c, lw=0.8, ls="--")
        tt = np.linspace(0, max(e["t"][-1] for e in rows if e["nx"] == nx), 400)
        ax.plot(tt, np.sin(wt["omega"] * tt), "k:", lw=0.8, label=f"σ {SIGMA_GUESS}, no damping")
        ax.axhline(0, color="grey", lw=0.5)
        ax.set_title(f"m = 1 on nx = {nx} (k = {wt['k']:.3f}); dashed: damped-oscillator fits")
        ax.set_xlabel("t (Δ/c_s)")
        ax.set_ylabel("interface h_1 / h0")
        ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cache", type=pathlib.Path, default=pathlib.Path("/tmp/thermal_capillary"))
    ap.add_argument("--runs", nargs="*", default=DEFAULT_RUNS, help="NX:CHI:H0:T_RUN:THERMO:RNG[:T], CHI a number or none")
    ap.add_argument("--temp", type=float, default=3e-4, help="T of the runs that do not name one")
    ap.add_argument("--out", type=pathlib.Path, default=OUT)
    ap.add_argument("--pressure-filter", default="none", help="the scene's pressure_filter (none or compensated)")
    args = ap.parse_args()
    args.cache.mkdir(parents=True, exist_ok=True)
    res = dict(command="python benchmarks/thermal_capillary.py " + " ".join(sys.argv[1:]),
               loadavg=" ".join(f"{v:.2f}" for v in os.getloadavg()), runs=[])
    raw = []
    for spec in args.runs:
        nx, chi, h0, t_run, thermo, rng, *T = spec.split(":")
        thermostat_interval(thermo)
        r = run(args.cache, int(nx), None if chi == "none" else float(chi), float(h0), float(t_run), thermo, int(rng), float(T[0]) if T else args.temp,
                args.pressure_filter)
        raw.append(r)
        res["runs"].append(run_facts(r))
        print("done", spec, round(r["wall_s"]), flush=True)
    ens = ensembles(raw)
    res["ensembles"] = [{k: v for k, v in e.items() if k not in ("t", "h", "V")} | dict(
        series=dict(t=e["t"][::5].tolist(), h=np.round(e["h"][::5], 5).tolist(), V=np.round(e["V"][::5], 4).tolist()))
        for e in ens]
    res["labels"] = labels(ens)
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "thermal_capillary.json").write_text(json.dumps(res, indent=1))
    write_md(res, args.out / "thermal_capillary.md")
    plot(res, ens, args.out / "thermal_capillary.png")
    print((args.out / "thermal_capillary.md").read_text())


if __name__ == "__main__":
    main()
