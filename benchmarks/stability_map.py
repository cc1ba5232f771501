"""The stability map of issue 20: per scheme, dt against every knob, each point's outcome.

Every new point is the paper's Rayleigh–Taylor scene (64², its defaults, float32) with dt and
one knob moved, for the three schemes: ``brunel`` (the paper's adiabatic scheme, CIC),
``energy`` (``forces=energy`` with its adapted defaults: TSC, ν = 0.5 of order 3) and ``theta``
(``scheme=incompressible``, the θ-scheme, CIC). Each point is first built without ``force``:
a ``LimitError`` makes it **refused** (the limit that refused it is kept); then it is built
with ``force=True`` and run with ``jaxpic.simulate`` to t = max(100, 6 e-folds of theory), at
most 400 (diagnostics every 0.5 time units, or every step where dt > 0.5), so that the map
also says what a refused point would have done. A run ends in one of:

* **within**: finite, and the m-mode rate (``diagnostics.measure_growth``) within ``ACCURACY``
  (5 %, what the test suite holds the schemes to against theory) of the scene's theory;
* **off**: finite and more than 5 % off (by how much), or with no exponential phase at all;
* **non-finite**: the step, time and quantities of ``NonFiniteError``.

The axes (each at 3 or 4 dt, ``DT``; the enforced dt limit of each point is read from the
forced scene: the Courant limit ``courant_limit / c_max``, BKZ's capillary limit, the pair
period's 1.5 n/ω, the θ-scheme's 2/N, one cell per step 1/|v|max and its growth per step
``GROWTH_STEP``/γ; a row cached before a check existed is given that check's verdict from its
own dt, knobs and theory, ``with_new_checks``):

* ``g``, gravity (c_s²/Δ); it moves c_max (the field that holds the heavier column up) and N;
* ``amplitude``, the seed's velocity (c_s), linear (0.01) to nonlinear from the start (5);
  the paper's is 0.1;
* ``y_size``, the interface thickness (cells), sub-cell (0.5) to wide (12);
* ``nu``, the relaxation ν and its order (the θ-scheme's ν is its PIC fraction, no order);
* ``n``, the grid (nx = ny = n, y_int = n/2; 32, 64, 128);
* ``sigma``, CSF's σ (explicit), up to and past BKZ's limit Δt_σ = (⟨ρ⟩/2πσ)^(1/2) (not the
  energy scheme, which refuses CSF: its force is not the gradient of an energy);
* ``sr_amplitude`` and ``r_eq``, the pair law's stiffness and range (eq. 26, ``short_range=
  "paper"``; grid coupling, the energy scheme's direct), on the 16² RT scene of
  ``benchmarks/pair_limit.py`` (ρ 2/6, y_size 2, pm_top 6), at 2 dt each: 64² with pairs is
  too slow for the shared core. Its theory ignores the pair pressure, so these points are run
  to t = 60 for whether they stay finite only (outcome "finite", no rate).

The axes ``benchmarks/limits.py`` measured are not rerun: its points (``limits.json``: the
Courant number per shape, the interface's distance to the walls, the mode against the grid,
particles per cell, the density ratio, float32 against float64, the uniform waves) are read
and classified the same way, with "refused" from ``jaxpic.stability``'s checks as they stand.

The grid 128² and the energy scheme (30-60 s a point) are the dearest; ``ORDER`` runs the cheap
and telling points first, so a partial run still draws every panel it has.

Run: ``python benchmarks/stability_map.py`` (new points are cached in
``benchmarks/results/stability_map.json`` as they finish, so a rerun runs only the missing
ones), ``--only brunel,theta`` for some schemes, ``--plot`` to redraw from the cache, ``--quick``
for a smoke run (a few short points into ``results/quick/``). Writes ``stability_map.md`` and
``stability_map_<scheme>.png``.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time
import warnings
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

ACCURACY = 0.05  # |rate/theory - 1| within which a point is "within" (the tests' 5 %)
SCHEMES = ("brunel", "energy", "theta")
SCHEME_DEFAULTS = {"brunel": {}, "energy": {"nu": 0.5, "nu_order": 3}, "theta": {}}
R_EQ_PAPER = math.sqrt(2.0 / 12.3)  # the scenes' default r_eq (jaxpic.scenes._short_range)
SCHEME_KW = {"brunel": {"forces": "brunel"}, "energy": {"forces": "energy"},
             "theta": {"scheme": "incompressible"}}
# dt per scheme: well inside, near, and past the default scene's enforced limit (brunel CIC
# C = 1.6 at dt 0.247; energy TSC C = 1.4 at dt 0.224; θ: one cell per step at dt 10 for the
# default seed's |v| = 0.1, N dt = 2 at dt 21.7).
DT = {"brunel": (0.1, 0.2, 0.26), "energy": (0.1, 0.2, 0.25), "theta": (1.0, 4.0, 8.0, 12.0)}
PAIR_AXES = ("sr_amplitude", "r_eq")
PAIR_T_END = 60.0  # the pair points: finite or not to t = 60, no rate (the theory has no pair pressure)
PAIR_RT = dict(nx=16, ny=16, y_int=8.0, y_size=2.0, rho1=2.0, rho2=6.0, pm_top=6.0, short_range="paper")
# axis -> (label, log x, {scheme: [(x, kwargs)]}, optional dt override per scheme)
NU = {"brunel": ((0.0, 1), (0.5, 1), (0.5, 3)), "energy": ((0.5, 3), (0.0, 1), (0.5, 1)),
      "theta": ((0.0, None), (0.05, None), (0.5, None), (1.0, None))}


def _nu_kw(nu, order):
    return {"nu": nu} | ({} if order is None else {"nu_order": order})


def axes(scheme: str) -> dict:
    """``{axis: (label, log_x, [(x, scene kwargs)], dts)}`` of the new sweeps for ``scheme``."""
    dts = DT[scheme]
    theta = scheme == "theta"
    out = {
        "g": ("g (c_s²/Δ)", True, [(g, {"g": g}) for g in ((0.01, 0.05, 0.2, 1.0) if theta
                                                           else (0.02, 0.05, 0.15))], dts),
        "amplitude": ("seed amplitude (c_s)", True,
                      [(a, {"amplitude": a}) for a in (0.01, 0.1, 0.3, 1.0, 5.0)], dts),
        "y_size": ("interface thickness y_size (cells)", True,
                   [(w, {"y_size": w}) for w in (0.5, 4.0, 12.0)], dts),
        "nu": ("ν (order)", False, [(i, _nu_kw(nu, o)) for i, (nu, o) in enumerate(NU[scheme])], dts),
        "n": ("grid nx = ny", True, [(n, {"nx": n, "ny": n, "y_int": n / 2})
                                     for n in ((32, 64) if scheme == "energy" else (32, 64, 128))], dts),
        "sigma": ("σ, CSF explicit", False,
                  [(s, {"sigma": s}) for s in ((0.0, 0.3, 1.0, 3.0) if theta else (0.0, 20.0, 40.0))],
                  (0.5, 1.0, 4.0) if theta else dts),
    }
    if scheme == "energy":  # CSF's force is not the gradient of an energy: the scheme refuses it
        del out["sigma"]
    pair_dt = (0.3, 1.0) if theta else (dts[0], dts[-1])
    coupling = {"sr_coupling": "direct"} if scheme == "energy" else {}
    out["sr_amplitude"] = ("pair stiffness sr_amplitude (16², r_eq 0.403)", True,
                           [(a, PAIR_RT | coupling | {"sr_amplitude": a, "r_eq": R_EQ_PAPER})
                            for a in (0.3, 1.0, 3.0)], dts if scheme == "brunel" else pair_dt)
    out["r_eq"] = ("pair range r_eq (16², A = 1)", True,
                   [(r, PAIR_RT | coupling | {"sr_amplitude": 1.0, "r_eq": r})
                    for r in (0.25, R_EQ_PAPER, 0.8)], pair_dt)
    return out


def nu_labels(scheme):
    return [f"{nu:g}" + ("" if o is None else f" ({o})") for nu, o in NU[scheme]]


def _key(scheme: str, kw: dict) -> str:
    """The cache key of a point: its kwargs less those at the scene's (or scheme's) default, so
    the default scene that every axis passes through is run once per dt."""
    import inspect

    from jaxpic.scenes import rayleigh_taylor

    defaults = {k: v.default for k, v in inspect.signature(rayleigh_taylor).parameters.items()}
    defaults |= {"nu": 0.0, "nu_order": 1} | SCHEME_DEFAULTS[scheme]
    return json.dumps([scheme, sorted((k, v) for k, v in kw.items() if defaults.get(k, object()) != v)])


def _tag(message: str) -> str:
    """The limit a ``LimitError`` message is about."""
    for needle, tag in (("Courant", "courant"), ("N dt", "buoyancy N dt"), ("cell per step", "cell per step"),
                        ("1 cell", "cell per step"), ("capillary", "BKZ"), ("omega dt/n", "pair period"),
                        ("gamma dt", "growth step"),
                        ("interface", "interface"), ("wavelength", "mode"), ("particles per cell", "ppc"),
                        ("rows", "rows"), ("row's", "rows"), ("rho2/rho1", "ratio")):
        if needle in message:
            return tag
    return "other"


def _build(scheme: str, kw: dict, force: bool):
    from jaxpic.scenes import rayleigh_taylor

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        scene = rayleigh_taylor(**SCHEME_KW[scheme], **kw, force=force)
    return scene, [str(w.message).split(":")[0][:120] for w in caught
                   if w.category.__name__ in ("LimitWarning",)]


def dt_limits(scheme: str, scene) -> dict:
    """The enforced dt limits of this scene (they do not depend on dt), by name."""
    import jax.numpy as jnp

    from jaxpic import theory
    from jaxpic.scenes._csf import REFUSE_FACTOR
    from jaxpic.scenes._short_range import pair_frequency
    from jaxpic.stability import PAIR_LIMIT

    s, dt = scene.settings, float(scene.settings["dt"])
    out = {}
    if "courant_number" in s:
        out["courant"] = s["courant_limit"] * dt / s["courant_number"]
    else:  # the θ-scheme: N dt < 2 and |v| dt < 1
        profile = theory.TanhProfile(s["rho1"], s["rho2"], s["y_int"], s["y_size"])
        out["buoyancy N dt"] = 2.0 / theory.short_wave_limit(abs(s["g"]), profile, s["ny"])
        out["cell per step"] = 1.0 / float(jnp.max(jnp.abs(scene.state.v)))
        if s.get("growth_limit"):
            out["growth step"] = s["growth_limit"] / scene.theory["growth_rate"]
    if s.get("sigma", 0) > 0:
        out["BKZ"] = REFUSE_FACTOR[s["csf_iteration"]] * scene.theory["capillary_dt_limit"]
    if s.get("short_range", "none") != "none":
        omega = s.get("pair_frequency") or pair_frequency(scene.config, scene.params, scene.state.x,
                                                          scene.state.species)
        out["pair period"] = PAIR_LIMIT * s.get("sr_substeps", 1) / float(omega)
    return out


def _gamma0(scheme: str, kw: dict) -> float:
    """The theory rate of the point's scene without CSF's σ."""
    scene, _ = _build(scheme, {k: v for k, v in kw.items() if k != "sigma"}, force=True)
    return scene.theory["growth_rate"]


def with_new_checks(row: dict) -> dict:
    """A row measured before ``stability.check_growth_step``, ``check_relaxation``,
    ``check_amplitude``, ``check_layered_pair_step`` and ``check_near_cutoff`` existed,
    given what they say now. Both are functions of the row's dt, knobs and theory alone: the
    θ-scheme's growth step is checked after its other dt checks, so an unrefused row past it is
    refused by it (``refused_later``); the compressible schemes' relaxation and amplitude warnings are
    added to ``warned``."""
    import math

    from jaxpic.stability import (GROWTH_STEP, PAIR_LIMIT, check_amplitude, check_layered_pair_step,
                                  check_near_cutoff, check_relaxation)

    if "kw" not in row:
        return row
    kw, row = row["kw"], dict(row)
    if row["scheme"] == "theta" and "theory" in row and "growth step" not in row.get("limits", {}):
        row["limits"] = dict(row["limits"], **{"growth step": GROWTH_STEP / row["theory"]})
        if not row["refused"] and row["theory"] * kw["dt"] > GROWTH_STEP:
            row.update(refused="growth step", refused_later=True)
    if row["scheme"] != "theta" and not row.get("warned"):
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            if "theory" in row:
                check_relaxation(kw.get("nu", 0), kw.get("nu_order", 1),
                                 2 * math.pi * kw.get("mode", 1) / kw.get("nx", 64), kw["dt"], row["theory"])
            check_amplitude(kw.get("amplitude", 0.1), "energy" if row["scheme"] == "energy" else "adiabatic")
            if kw.get("sigma", 0) > 0 and "theory" in row:
                check_near_cutoff(kw["sigma"], row["theory"], _gamma0(row["scheme"], kw))
            if "pair period" in row.get("limits", {}) and row["scheme"] == "brunel":
                check_layered_pair_step(PAIR_LIMIT * kw["dt"] / row["limits"]["pair period"], "adiabatic",
                                        kw.get("sr_coupling", "grid"))
        if caught:
            row.update(warned=[str(w.message)[:120] for w in caught], warned_later=True)
    return row


def classify(row: dict) -> str:
    """``within``, ``off`` or ``non-finite`` from a run's row (``limits.run_point``), or
    ``finite`` where there was no rate to compare."""
    if not row["finite"]:
        return "non-finite"
    if "theory" not in row:
        return "finite"
    if row.get("rate") is None:
        return "off"
    return "within" if abs(row["error"]) <= ACCURACY else "off"


def measure_point(scheme: str, kw: dict, t_end: float) -> dict:
    """One point: refused or not, the forced run's outcome and the enforced dt limits."""
    from limits import run_point

    row = dict(scheme=scheme, kw=kw)
    try:
        _, warned = _build(scheme, kw, force=False)
        row.update(refused=None, warned=warned)
    except ValueError as err:
        if type(err).__name__ != "LimitError":
            return row | dict(refused=None, invalid=str(err), outcome="invalid")
        row.update(refused=_tag(str(err)), message=str(err)[:300])
    try:
        scene, _ = _build(scheme, kw, force=True)
    except ValueError as err:  # a knob the scheme does not take, refused only past the limit
        return row | dict(invalid=str(err), outcome="invalid")
    row["limits"] = dt_limits(scheme, scene)
    theory = scene.theory.get("growth_rate")
    pairs = kw.get("short_range", "none") != "none"
    fit = theory is not None and math.isfinite(theory) and theory > 0 and not pairs
    if fit:
        horizon = max(t_end, min(4 * t_end, 6.0 / theory))
    else:
        horizon = min(t_end, PAIR_T_END) if pairs else t_end
    row.update(t_end=horizon, courant=scene.settings.get("courant_number"),
               **run_point(scene, horizon, fit=fit))
    row["outcome"] = classify(row)
    return row


# the order points run in (a partial run has the cheap and the telling ones): the θ-scheme
# (cheapest), the paper's scheme, the energy scheme's g, amplitude and ν, the pair axes of the
# θ and paper's schemes, then the rest
ORDER = [("theta", "non-pair"), ("brunel", "non-pair"), ("energy", "g"), ("energy", "amplitude"),
         ("energy", "nu"), ("theta", "pair"), ("brunel", "pair"), ("energy", "non-pair"),
         ("energy", "pair")]


def _rank(scheme: str, axis: str) -> int:
    kind = "pair" if axis in PAIR_AXES else "non-pair"
    return next(i for i, (s, a) in enumerate(ORDER) if s == scheme and a in (None, axis, kind))


# points off the axes' dt grid (the paper's scheme): the Courant band C = 1.2-1.5 on 32² and
# 128² (c_max 5.74 and 7.70), and σ between 20 and 40 (the mode near its cut-off)
EXTRA = {"brunel": [("n", n, {"nx": n, "ny": n, "y_int": n / 2, "dt": dt})
                    for n, dts in ((32, (0.209, 0.2265, 0.244, 0.2527, 0.2597)),
                                   (128, (0.169, 0.182, 0.1884, 0.195))) for dt in dts]
         + [("sigma", s, {"sigma": s, "dt": 0.1}) for s in (25.0, 30.0, 35.0)]}


def plan(quick: bool) -> list[tuple[str, str, float, dict]]:
    """Every new point as ``(scheme, axis, x, kwargs)`` (kwargs include dt), in ``ORDER``."""
    out = []
    for scheme in SCHEMES:
        for axis, (_, _, values, dts) in axes(scheme).items():
            for dt in (dts[-1:] if quick else dts):
                for x, kw in (values[:1] if quick else values):
                    out.append((scheme, axis, x, kw | {"dt": dt}))
        if not quick:
            out += [(scheme, axis, x, kw) for axis, x, kw in EXTRA.get(scheme, [])]
    return sorted(out, key=lambda p: _rank(p[0], p[1]))


# ---- limits.json, read and classified with the checks as they stand ---------------------------

def _refusal(check, *args) -> str | None:
    from jaxpic.stability import LimitError

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            check(*args)
        except LimitError as err:
            return _tag(str(err))
    return None


def _kept_rows(limits: dict) -> list[dict]:
    """The points of ``limits.json`` as map rows ``(scheme, axis, x, dt, refused, outcome, ...)``."""
    from jaxpic.stability import (COURANT_LIMIT, LAYERED_COURANT, check_interface, check_mode,
                                  check_particles)

    out = []
    for r in limits.get("courant", []):
        scheme = "brunel" if r["forces"] == "brunel" else "energy"
        limit = LAYERED_COURANT[("adiabatic" if scheme == "brunel" else "energy", r["shape"])]
        if r["t_end"] > 100:
            continue  # the LONG reruns: the map's horizon is t = 100
        out.append(dict(r, scheme=scheme, axis="shape", x=r["shape"],
                        refused="courant" if r["courant"] > limit else None,
                        limits={"courant": limit * r["dt"] / r["courant"]}))
    for r in limits.get("waves", []):
        out.append(dict(r, scheme="brunel", axis="waves", x=f"{r['wave']} {r['shape']}", dt=r["courant"],
                        refused="courant" if r["courant"] > COURANT_LIMIT else None,
                        limits={"courant": COURANT_LIMIT}))
    for r in limits.get("interface", []):
        out.append(dict(r, scheme="brunel", axis="wall", x=r["wall"], dt=0.1,
                        refused=_refusal(check_interface, r["y_int"], r["y_size"], 64)))
    for r in limits.get("mode", []):
        out.append(dict(r, scheme="brunel", axis="mode", x=r["wavelength"], dt=0.1,
                        refused=_refusal(check_mode, r["mode"], 64, r["shape"])))
    for name, xkey in (("ppc", "ppc"), ("ratio", None)):
        for r in limits.get(name, []):
            scheme = "brunel" if r["scheme"] == "adiabatic" else "theta"
            rho1, rho2 = (r["ppc"], 4.1 * r["ppc"]) if name == "ppc" else (r["rho1"], r["rho2"])
            out.append(dict(r, scheme=scheme, axis=name, x=r[xkey] if xkey else rho2 / rho1,
                            refused=_refusal(check_particles, rho1, rho2, 64, r["n_row"], r["scheme"])))
    for r in limits.get("dtype", []):
        scheme = "brunel" if r["scheme"] == "adiabatic" else "theta"
        out.append(dict(r, scheme=scheme, axis="dtype",
                        x=f"{r['dtype']}" + ("" if r["tol"] is None else f" tol {r['tol']:g}"), refused=None))
    for r in out:
        r["outcome"] = classify(r)
    return out


KEPT_AXES = {"shape": ("shape (limits.json, Courant)", False),
             "waves": ("uniform waves, C (limits.json)", False),
             "wall": ("interface to wall, cells (dt 0.1)", False),
             "mode": ("wavelength nx/m, cells (dt 0.1)", True),
             "ppc": ("light-fluid particles per cell", True), "ratio": ("density ratio ρ2/ρ1", True),
             "dtype": ("dtype (limits.json)", False)}


# ---- the figure ------------------------------------------------------------------------------

COLOURS = {"within": "tab:green", "off": "tab:orange", "non-finite": "tab:red", "finite": "tab:blue",
           "invalid": "lightgrey"}


def _label(r: dict) -> str:
    if r["outcome"] == "non-finite":
        return f"t{r['t']:.0f}"
    if r.get("rate") is None:
        return "—" if "theory" in r else ""
    return f"{r['error'] * 100:+.0f}"


def draw(scheme: str, rows: list[dict], path: Path) -> None:
    """One figure: a panel per axis, dt up, the axis across; marker colour the (forced) run's
    outcome, a square black edge where the scene is refused; the enforced dt limit as a line."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.lines import Line2D

    new = axes(scheme)
    names = [a for a in new if any(r["axis"] == a for r in rows)]
    names += [a for a in KEPT_AXES if any(r["axis"] == a for r in rows)]
    cols = 4
    nrow = math.ceil(len(names) / cols)
    fig, grid = plt.subplots(nrow, cols, figsize=(4.2 * cols, 3.4 * nrow), squeeze=False)
    for ax in grid.flat[len(names):]:
        ax.set_visible(False)
    for ax, name in zip(grid.flat, names, strict=False):
        pts = [r for r in rows if r["axis"] == name]
        label, logx = (new[name][0], new[name][1]) if name in new else KEPT_AXES[name]
        categorical = isinstance(pts[0]["x"], str)
        cats = sorted({r["x"] for r in pts}) if categorical else None
        xs = [cats.index(r["x"]) if categorical else r["x"] for r in pts]
        for x, r in zip(xs, pts, strict=True):
            ax.scatter([x], [r["dt"]], s=70, c=COLOURS[r["outcome"]], marker="s" if r["refused"] else "o",
                       edgecolors="black" if r["refused"] else "none", linewidths=1.6, zorder=3)
            ax.annotate(_label(r), (x, r["dt"]), textcoords="offset points", xytext=(0, 7),
                        ha="center", fontsize=6.5)
        # the enforced dt limit of each axis value: the smallest of the point's dt limits
        lim = {}
        for x, r in zip(xs, pts, strict=True):
            if r.get("limits"):
                lim[x] = min(lim.get(x, math.inf), min(r["limits"].values()))
        if lim and not categorical:
            lx = sorted(lim)
            ax.plot(lx, [lim[x] for x in lx], "k--", lw=1, zorder=2)
            top = max(max(r["dt"] for r in pts), max(lim.values())) * 1.6
            ax.fill_between(lx, [lim[x] for x in lx], top, color="grey", alpha=0.15, zorder=1)
        elif lim:
            for x, v in lim.items():
                ax.plot([x - 0.3, x + 0.3], [v, v], "k--", lw=1)
        if categorical:
            ax.set_xticks(range(len(cats)), cats, rotation=30, fontsize=7, ha="right")
        elif name == "nu":
            ax.set_xticks(range(len(NU[scheme])), nu_labels(scheme), fontsize=8)
        else:
            if logx:
                ax.set_xscale("log")
            ticks = sorted(set(xs))
            ax.set_xticks(ticks, [f"{t:.3g}" for t in ticks], fontsize=7,
                          rotation=45 if len(ticks) > 6 else 0)
            ax.minorticks_off()
        if scheme == "theta" or name in ("sr_amplitude", "r_eq"):
            ax.set_yscale("log")
        if len({r["dt"] for r in pts}) == 1 and not lim:  # one dt (limits.json's sections)
            ax.set_ylim(0, 2 * pts[0]["dt"])
        ax.set_xlabel(label, fontsize=8)
        ax.set_ylabel("C = c_max dt" if name == "waves" else "dt", fontsize=8)
        ax.tick_params(labelsize=7)
        ax.margins(x=0.15, y=0.2)
    handles = [Line2D([], [], marker="o", ls="", color=COLOURS[k], label=t) for k, t in (
        ("within", f"finite, within {ACCURACY:.0%} of theory"),
        ("off", "finite, off (% shown; — no exp. phase)"),
        ("non-finite", "non-finite (t shown)"), ("finite", "finite (no theory compared)"))]
    handles += [Line2D([], [], marker="s", ls="", mfc="white", mec="black", mew=1.6,
                       label="refused by jaxpic.stability (colour: the forced run)"),
                Line2D([], [], ls="--", color="black", label="enforced dt limit (shaded: refused)")]
    fig.legend(handles=handles, loc="lower center", ncol=3, fontsize=8, frameon=False)
    fig.suptitle(f"Stability map, {scheme} (RT 64² unless the panel says; float32; to t ≥ 100)")
    fig.tight_layout(rect=(0, 0.06, 1, 0.97))
    fig.savefig(path, dpi=110)
    plt.close(fig)


# ---- the table -------------------------------------------------------------------------------

def _outcome_text(r: dict) -> str:
    if r["outcome"] == "invalid":
        return f"not built: {r['invalid'][:80]}"
    if r["outcome"] == "non-finite":
        return f"non-finite at t = {r['t']:.4g} (step {r['step']}; {', '.join(r['quantities'])})"
    if r["outcome"] == "finite":
        return "finite"
    if r.get("rate") is None:
        return "finite; no exponential phase"
    return f"finite; {r['error']:+.1%} ({'within' if r['outcome'] == 'within' else 'off'})"


def table(rows: list[dict], header: str) -> str:
    lines = ["# The stability map", "", header, ""]
    lines += ["| scheme | points | refused | within 5 % | off | non-finite | finite (no theory) |",
              "|---|---|---|---|---|---|---|"]
    for scheme in SCHEMES:
        for source, new in (("new", True), ("limits.json", False)):
            mine = {(_key(scheme, r["kw"]) if new else id(r)): r for r in rows
                    if r["scheme"] == scheme and ("kw" in r) == new}.values()  # each point once
            lines.append(f"| {scheme}, {source} | {len(mine)} | {sum(bool(r['refused']) for r in mine)} | "
                         + " | ".join(str(sum(r["outcome"] == k and not r["refused"] for r in mine))
                                      for k in ("within", "off", "non-finite", "finite")) + " |")
    lines += ["", "Each point counted once (the default scene lies on every axis); the outcome columns "
              "count the points not refused; a refused point's forced run is in the rows below.",
              "Silent failures (not refused, not warned, and off or non-finite) are marked **silent**; "
              "'(new)' marks a refusal, and 'now warned' a warning, by a check added after the point ran "
              "(`stability.check_growth_step`, `check_relaxation`, `check_amplitude`, "
              "`check_layered_pair_step`, `check_near_cutoff`: functions of the row's dt, knobs and "
              "theory, applied to the cached row)."]
    for scheme in SCHEMES:
        lines += ["", f"## {scheme}", "",
                  "| axis | value | dt | C | refused by | dt limits | outcome (forced where refused) |",
                  "|---|---|---|---|---|---|---|"]
        for r in (r for r in rows if r["scheme"] == scheme):
            lim = ", ".join(f"{k} {v:.3g}" for k, v in (r.get("limits") or {}).items())
            silent = (not r["refused"] and not r.get("warned") and "warned" in r
                      and r["outcome"] in ("off", "non-finite"))
            x = r["x"] if not isinstance(r["x"], float) else f"{r['x']:g}"
            if r["axis"] == "nu":
                x = nu_labels(scheme)[r["x"]]
            c = r.get("courant")
            lines.append(f"| {r['axis']} | {x} | {r['dt']:g} | {'' if c is None else format(c, '.2f')} | "
                         f"{r['refused'] or ''}{' (new)' if r.get('refused_later') else ''} | {lim} | "
                         f"{_outcome_text(r)}{' **silent**' if silent else ''}"
                         f"{' (now warned: new check)' if r.get('warned_later') else ''} |")
    return "\n".join(lines) + "\n"


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="a few short points (smoke run)")
    parser.add_argument("--only", default=",".join(SCHEMES), help="comma-separated schemes to run")
    parser.add_argument("--plot", action="store_true", help="only redraw from the cache")
    args = parser.parse_args(argv)
    only = args.only.split(",")
    if set(only) - set(SCHEMES):
        parser.error(f"--only takes schemes of {', '.join(SCHEMES)}; got {args.only!r}")
    results = HERE / "results" / ("quick" if args.quick else "")
    results.mkdir(parents=True, exist_ok=True)
    cache_path = results / "stability_map.json"
    cache = json.loads(cache_path.read_text()) if cache_path.exists() else {}
    t_end = 20.0 if args.quick else 100.0
    t0, load0, ran = time.perf_counter(), os.getloadavg()[0], 0
    todo = [] if args.plot else [p for p in plan(args.quick) if p[0] in only]
    for scheme, axis, x, kw in todo:
        key = _key(scheme, kw)
        if key in cache:
            continue
        row = measure_point(scheme, kw, t_end)
        cache[key] = row
        ran += 1
        tmp = cache_path.with_suffix(".tmp")
        tmp.write_text(json.dumps(cache, indent=1))
        tmp.replace(cache_path)
        print(f"{scheme} {axis}={x} dt={kw['dt']}: {row.get('refused') or 'accepted'}, {_outcome_text(row)} "
              f"({row.get('wall_s', 0):.0f} s)", flush=True)
    rows = [dict(with_new_checks(cache[_key(s, kw)]), axis=a, x=x, dt=kw["dt"])
            for s, a, x, kw in plan(args.quick) if _key(s, kw) in cache]
    limits_path = HERE / "results" / "limits.json"
    if limits_path.exists() and not args.quick:
        rows += _kept_rows(json.loads(limits_path.read_text()))
    header = (f"Generated by `python benchmarks/stability_map.py{' --quick' if args.quick else ''}`: this "
              f"call ran {ran} new points in {time.perf_counter() - t0:.0f} s (load average {load0:.1f} at "
              f"start, {os.getloadavg()[0]:.1f} at end, 2 CPU cores shared); the new points' own run time "
              f"sums to {sum(r.get('wall_s', 0) for r in cache.values()):.0f} s. "
              "Rows of axes shape, waves, wall, mode, ppc, ratio and dtype are `limits.json`'s "
              "(`benchmarks/limits.py`), not rerun; 'refused' there is `jaxpic.stability` as it stands. "
              f"Accuracy: the m-mode rate within {ACCURACY:.0%} of the scene's theory. "
              "C: the Courant number c_max dt (compressible schemes).")
    (results / "stability_map.md").write_text(table(rows, header))
    for scheme in SCHEMES:
        mine = [r for r in rows if r["scheme"] == scheme]
        if mine:
            draw(scheme, mine, results / f"stability_map_{scheme}.png")
    print(f"{ran} new points; {len(rows)} rows; wrote {results}/stability_map.*")


if __name__ == "__main__":
    main()
