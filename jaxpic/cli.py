"""Command line: ``jaxpic run SCENE …``, ``jaxpic plot FILE.h5``, ``jaxpic convert FILE.h5``,
``jaxpic theory``, ``jaxpic sweep SCENE --vary NAME=V1,V2 …``, ``jaxpic fit SCENE --sigma-target S …``.

``--set NAME=VALUE`` reaches every keyword of the scene function (``jaxpic run SCENE --help-set``
lists them with their defaults). Unknown names and bad values are refused before anything runs.
"""

from __future__ import annotations

import argparse
import dataclasses
import functools
import inspect
import json
import math
import os
import sys
import time
import warnings

DEFAULT_T_END = {"rayleigh-taylor": 100.0, "uniform-gas": 20.0, "sound-wave": 70.0,
                 "magnetosonic-wave": 50.0, "alfven-wave": 35.0, "crystal": 20.0, "liquid-drop": 40.0,
                 "capillary-wave": 300.0, "laplace-drop": 100.0}



def compilation_cache() -> str | None:
    """Switch on JAX's persistent compilation cache for this process; returns its directory
    (``None``: off).

    A new process otherwise compiles every executable again, the scene build's few and the
    run's scan, which is most of a short run's start (``benchmarks/results/startup.md``).
    The cache lives in ``$JAXPIC_COMPILATION_CACHE`` if that names a directory, else in
    ``$XDG_CACHE_HOME/jaxpic/xla`` (``~/.cache/jaxpic/xla``); ``JAXPIC_COMPILATION_CACHE=0``
    (or ``off``) turns it off. A cache directory already set, by ``JAX_COMPILATION_CACHE_DIR``
    (the user's own, or the test suite's) or ``jax.config``, is kept. Every executable is kept,
    however quick its compile (the small ones are most of the count), unless
    ``JAX_PERSISTENT_CACHE_MIN_COMPILE_TIME_SECS`` says otherwise. A cached executable is the one
    XLA compiled for the same program, so results are unchanged."""
    import jax

    setting = os.environ.get("JAXPIC_COMPILATION_CACHE", "").strip()
    if setting.lower() in ("0", "off", "false", "no"):
        jax.config.update("jax_enable_compilation_cache", False)
        return None
    default = os.path.join(os.environ.get("XDG_CACHE_HOME") or os.path.expanduser("~/.cache"),
                           "jaxpic", "xla")
    path = (os.environ.get("JAX_COMPILATION_CACHE_DIR") or jax.config.jax_compilation_cache_dir
            or setting or default)
    jax.config.update("jax_compilation_cache_dir", path)
    if "JAX_PERSISTENT_CACHE_MIN_COMPILE_TIME_SECS" not in os.environ:
        jax.config.update("jax_persistent_cache_min_compile_time_secs", 0.0)
    return path


def _annotation(fn, name) -> str:
    param = inspect.signature(fn).parameters.get(name)  # a scheme knob is not in the signature
    return "" if param is None else str(param.annotation)


def parse_sets(scene_name: str, fn, items) -> dict:
    """``["mode=2", "g=0.1"]`` → ``{"mode": 2, "g": 0.1}``, typed by the scene's defaults."""
    from .scenes import scene_parameters

    allowed = scene_parameters(fn)
    out = {}
    for item in items or []:
        if "=" not in item:
            raise ValueError(f"--set expects NAME=VALUE; got {item!r}.")
        name, text = item.split("=", 1)
        name = name.strip().replace("-", "_")
        if name not in allowed:
            raise ValueError(f"unknown parameter {name!r} for scene {scene_name}; allowed: "
                             f"{', '.join(sorted(allowed))}.")
        default, annotation = allowed[name], _annotation(fn, name)  # a None default: its annotation
        kind = next((k for k in (bool, int, float) if isinstance(default, k)
                     or annotation.startswith(k.__name__)), str)
        try:
            value = text.lower() in ("1", "true", "yes") if kind is bool else kind(text)
        except ValueError:
            raise ValueError(f"parameter {name!r} needs a {kind.__name__} value; "
                             f"got {text!r}.") from None
        out[name] = value
    return out


def check_writable(path: str, what: str = "--out") -> str:
    """Refuse, before anything runs, an output path that cannot be written: its directory is
    made if missing and a scratch file is created and removed there (as the final write will)."""
    import tempfile

    if os.path.isdir(path):
        raise ValueError(f"{what} {path!r} is a directory; give a file name.")
    directory = os.path.dirname(os.path.abspath(path))
    try:
        os.makedirs(directory, exist_ok=True)
        with tempfile.TemporaryFile(dir=directory):
            pass
    except OSError as err:
        raise ValueError(f"{what} {path!r} cannot be written: {err.strerror} ({directory}).") from None
    if os.path.exists(path) and not os.access(path, os.W_OK):
        raise ValueError(f"{what} {path!r} exists and is not writable.")
    return path


def _steps(args, dt: float, default_t_end: float, step0: int = 0, t0: float = 0.0) -> int:
    """The step a run goes to: ``--steps`` (counted from step 0), else the step at which it
    reaches ``--t-end`` (or ``default_t_end``) from step ``step0`` at time ``t0`` with this ``dt``
    (a restart's may differ from the file's)."""
    if args.steps is not None and args.t_end is not None:
        raise ValueError("give --t-end or --steps, not both.")
    if args.steps is not None:
        if args.steps <= 0:
            raise ValueError(f"--steps must be > 0; got {args.steps!r}.")
        return args.steps
    t_end = default_t_end if args.t_end is None else args.t_end
    if not t_end > 0:
        raise ValueError(f"--t-end must be > 0; got {t_end!r}.")
    n = round((t_end - t0) / dt)
    return step0 + (n if step0 else max(1, n))


def _help_set(fn) -> int:
    from .openpmd import UNITS
    from .scenes import describe_parameters, scene_parameters

    doc = describe_parameters(fn) | {k: f"openPMD reference scale: {m}" for k, (_, m) in UNITS.items()}
    params = scene_parameters(fn) | {k: d for k, (d, _) in UNITS.items()}
    width = max(len(f"{n} = {d!r}") for n, d in params.items())
    for name, default in params.items():
        print(f"  {f'{name} = {default!r}':<{width}}  {doc.get(name, '')}")
    return 0


def _print_warnings(caught) -> None:
    """One line per warning of the scene's build (once, where a thermal start's twin repeats
    it): a refusal forced past, loudly."""
    from .stability import AdaptedDefaults, ForcedWarning

    for w in {(w.category, str(w.message)): w for w in caught}.values():
        kind = ("WARNING (--force)" if issubclass(w.category, ForcedWarning) else
                "note" if issubclass(w.category, AdaptedDefaults) else "warning")
        print(f"{kind}: {w.message}", file=sys.stderr)


def _run(args) -> int:
    from .scenes import SCENES

    if args.scene not in SCENES:
        print(f"error: unknown scene {args.scene!r}; choose from {', '.join(SCENES)}.", file=sys.stderr)
        return 2
    fn = SCENES[args.scene]
    if args.help_set:
        return _help_set(fn)
    if args.devices is not None:  # before any JAX operation: on a CPU, that many host devices
        from . import sweep

        try:
            sweep.use_every_core(args.devices)
        except ValueError as err:
            print(f"error: --{err}", file=sys.stderr)
            return 2
    with warnings.catch_warnings(record=True) as caught:  # printed one line each, below
        warnings.simplefilter("always")
        try:
            plan = _plan_run(args, fn)
        except ValueError as err:
            _print_warnings(caught)
            print(f"error: {err}", file=sys.stderr)
            return 2
    _print_warnings(caught)
    return run_scene(**plan, progress=not args.no_progress, checkpoint_every_s=args.checkpoint_every,
                     devices=args.devices)


def _plan_run(args, fn) -> dict:
    """``run_scene``'s arguments for ``jaxpic run``: the scene built (or rebuilt from the
    ``--restart`` file, with its start), the steps, the cadences and the outputs, every one
    checked; a ``ValueError`` names what is wrong."""
    from .diagnostics import thermal_seeded
    from .scenes import scene_parameters

    units, items = split_units(args.set)
    sets = parse_sets(args.scene, fn, items)
    law = None
    if args.law_from is not None:
        if args.restart is not None:
            raise ValueError("--law-from builds a new run; a --restart continues the law of its file "
                             "(recorded in its settings' law_from).")
        law, sets = _law_from(args.law_from, args.scene, sets)
    if args.force and "force" not in scene_parameters(fn):
        raise ValueError(f"--force: scene {args.scene} has no refusal to run past.")
    start, restarts = None, []
    if args.restart is not None:
        from .record import resume

        scene, start, info = resume(args.restart, changes=sets, force=args.force)
        if scene.name != args.scene:
            raise ValueError(f"--restart {args.restart!r} is a {scene.name} run, not {args.scene}.")
        for name, given, stored in (("--save-every", args.save_every, info["save_every"]),
                                    ("--snapshot-every", args.snapshot_every, info["snapshot_every"])):
            if given is not None and given != stored:
                raise ValueError(f"{name} must stay {stored} on a restart (the file's cadence); "
                                 f"got {given}.")
        save_every, snapshot_every = info["save_every"], info["snapshot_every"]
        total = _steps(args, float(scene.params.dt), info["t_end"], info["step"], info["t"])
        if total <= info["step"]:
            raise ValueError(f"the run in {args.restart!r} is at step {info['step']} already; "
                             f"ask for more with --steps or --t-end (total from t = 0).")
        if info["skipped"]:
            print(f"note: {args.restart} went non-finite; continuing from its last sound snapshot, "
                  f"step {info['step']} (the later ones, {', '.join(map(str, info['skipped']))}, "
                  "move particles a cell or more per step: the blow-up had begun)")
        restarts = info["restarts"] + [{"file": os.path.abspath(args.restart), "step": info["step"]}]
        out = args.out or args.restart
        units = _file_units(args.restart) | units  # the file's scales unless --set changes them
    twin = None
    if args.restart is None:
        scene = fn(**(sets | {"force": True} if args.force else sets))
        if law is not None:
            scene = dataclasses.replace(scene, settings={**scene.settings, "law_from": law})
        if thermal_seeded(scene):  # its own noise grows too: the rate is read on the twin difference
            twin = fn(**(sets | {"amplitude": 0.0} | ({"force": True} if args.force else {})))
        total = _steps(args, float(scene.params.dt), DEFAULT_T_END.get(args.scene, 50.0))
        save_every = args.save_every or 10
        if save_every <= 0:
            raise ValueError(f"--save-every must be a positive integer; got {save_every!r}.")
        snapshot_every = args.snapshot_every or save_every * max(1, math.ceil(total / save_every / 5))
        if snapshot_every <= 0 or snapshot_every % save_every:
            raise ValueError(f"--snapshot-every ({snapshot_every}) must be a positive multiple "
                             f"of --save-every ({save_every}).")
        out = args.out or os.path.join("runs", f"{scene.name}.h5")
    if args.no_figure and args.figure:
        raise ValueError("--no-figure and --figure ask for opposite things; give one.")
    figure = None if args.no_figure else args.figure or os.path.splitext(out)[0] + ".png"
    check_writable(out)
    if figure is not None:
        check_writable(figure, "--figure")
    return dict(scene=scene, n_steps=total, save_every=save_every, snapshot_every=snapshot_every,
                out=out, figure=figure, start=start, restarts=restarts, units=units, twin=twin)


def split_units(items) -> tuple[dict, list]:
    """``--set`` items → (the openPMD reference scales they set, the rest for the scene).

    ``unit_length``, ``unit_time`` and ``unit_mass`` (``jaxpic.openpmd.UNITS``) are not scene
    parameters: they label the file's numbers in SI and change nothing that runs."""
    from .openpmd import UNITS

    units, rest = {}, []
    for item in items or []:
        name, _, text = item.partition("=")
        key = name.strip().replace("-", "_")
        if key not in UNITS:
            rest.append(item)
            continue
        try:
            value = float(text)
        except ValueError:
            raise ValueError(f"{key} needs a float value; got {text!r}.") from None
        if not (math.isfinite(value) and value > 0):
            raise ValueError(f"{key} must be a finite number > 0; got {text!r}.")
        units[key] = value
    return units, rest


def _file_units(path) -> dict:
    import h5py

    from .openpmd import UNITS

    with h5py.File(path, "r") as f:
        return {k: float(f.attrs[k]) for k in UNITS if k in f.attrs}


def _law_from(path: str, scene_name: str, sets: dict):
    """``(record, knobs)``: the fitted law of ``path`` for ``scene_name`` with the user's
    ``--set`` on top, and what the run file records (``settings["law_from"]``); prints one line."""
    from .fit import law_from_file

    law = law_from_file(path, scene_name)
    print(law.describe())
    over = {k: v for k, v in sets.items() if k in law.knobs and sets[k] != law.knobs[k]}
    if over:
        print("  --set on top: " + ", ".join(f"{k} = {v}" for k, v in over.items()))
    record = law.record() | ({"overridden": over} if over else {})
    return record, law.knobs | sets


def run_scene(scene, n_steps, save_every, snapshot_every, out, figure, progress=True, start=None,
              restarts=(), checkpoint_every_s: float = 60.0, units: dict | None = None,
              devices: int | None = None, twin=None) -> int:
    """Run to step ``n_steps`` (from ``start`` if given), measure, write the HDF5 file and the
    figure (none where ``figure`` is ``None``), print a summary. While it runs, the file is
    rewritten (whole) at a snapshot once
    ``checkpoint_every_s`` seconds have passed since the last write, with ``complete = False``,
    so a stopped run can be continued with ``--restart``. A run that goes non-finite keeps its
    file up to the last finite chunk, marked ``status = "incomplete: non-finite at step N (…)"``,
    prints one line (the step, the quantity, the likely cause and the restart to try) and
    returns 1. ``devices``: run over that many devices in slabs along x (``jaxpic.slabs``)
    instead of on one. ``twin``: the unseeded twin of a thermal start (``amplitude=0``, the same
    melt), run for the same steps after it; the growth rate is then that of |a − a_twin|, the
    difference of the two runs' ``mode_projection`` (the thermal noise cancels), stored as the
    file's ``twin_mode_projection`` series."""
    from . import io
    from .diagnostics import TWIN_MAX_RESIDUAL, measure_growth, measure_twin_growth, thermal_seeded
    from .plot import plot_run
    from .record import sound
    from .simulate import NonFiniteError, simulate
    from .stability import retry_dt

    step0 = 0 if start is None else int(start.state.step)
    dt = float(scene.params.dt)
    t_end = (0.0 if start is None else float(start.state.t)) + (n_steps - step0) * dt
    n = scene.settings.get("n_particles")
    print(f"{scene.name}: {n} particles on {scene.config.grid.nx}x{scene.config.grid.ny}, "
          f"{n_steps - step0} steps of dt = {dt:g}"
          + (f", continuing from step {step0} of {restarts[-1]['file']}" if restarts else ""))
    attrs = {"n_steps": n_steps, "t_end": t_end, "save_every": save_every,
             "snapshot_every": snapshot_every, "restarts": json.dumps(list(restarts)), **(units or {})}
    if restarts:
        attrs.update(restarted_from=restarts[-1]["file"], restart_step=restarts[-1]["step"])
    last_write = [time.perf_counter()]

    def checkpoint(partial):
        if time.perf_counter() - last_write[0] >= checkpoint_every_s:
            io.write_run(out, scene, partial, {**attrs, "complete": False, "status": (
                f"incomplete: checkpoint at step {partial.snapshots[-1]['step']}")})
            last_write[0] = time.perf_counter()

    run = functools.partial(simulate, progress=progress)
    if devices is not None:
        import jax

        from .slabs import Slabs, run_slabs

        if devices > len(jax.devices()):
            print(f"error: --devices {devices}: JAX sees {len(jax.devices())} device(s).", file=sys.stderr)
            return 2
        try:
            Slabs(scene.config, devices)
        except ValueError as err:
            print(f"error: --devices {devices}: {err}", file=sys.stderr)
            return 2
        run = functools.partial(run_slabs, devices=jax.devices()[:devices])
        print(f"  in {devices} slabs along x, one a device ({jax.devices()[0].platform})")
    t0 = time.perf_counter()
    try:
        result = run(scene, n_steps - step0, save_every=save_every, snapshot_every=snapshot_every,
                     start=start, on_snapshot=checkpoint)
    except NonFiniteError as err:
        status = f"incomplete: non-finite at step {err.step} ({', '.join(err.quantities)})"
        io.write_run(out, scene, err.result, {**attrs, "complete": False, "status": status})
        smaller = retry_dt(scene.settings)
        last = next((snap for snap in reversed(err.result.snapshots) if sound(snap, smaller)),
                    err.result.snapshots[0])
        print(f"error: {err} Kept {out} ({status}); continue it from its last sound snapshot "
              f"(step {last['step']}, t = {last['t']:.4g}) with a smaller dt: jaxpic run "
              f"{scene.name} --restart {out} --set dt={smaller:g}", file=sys.stderr)
        return 1
    wall = time.perf_counter() - t0
    attrs.update(wall_time_s=wall, complete=True, status="complete")
    d = result.diagnostics
    if twin is not None:  # the seeded run less its unseeded twin: the thermal noise cancels
        print(f"  the unseeded twin (amplitude 0, the same melt): {n_steps} steps")
        d_twin = run(twin, n_steps, save_every=save_every).diagnostics
        d["twin_mode_projection"] = d_twin["mode_projection"]
        attrs["growth_method"] = "twin difference |a - a_twin|, a = mode_projection"
    if scene.mode is not None and "growth_rate" in scene.theory:
        attrs["growth_rate_theory"] = scene.theory["growth_rate"]
        if "growth_rate_classical" in scene.theory:
            attrs["growth_rate_classical"] = scene.theory["growth_rate_classical"]
        try:
            fit = (measure_growth(d["t"], d["mode_amplitude"], d["kinetic_energy"]) if twin is None
                   else measure_twin_growth(d["t"], d["mode_projection"], d["twin_mode_projection"],
                                            d["kinetic_energy"]))
        except ValueError as err:
            attrs["growth_status"] = str(err)
        else:
            attrs.update(growth_rate=fit["growth_rate"], growth_rate_kinetic=fit["growth_rate_kinetic"],
                         growth_rate_local=fit["growth_rate_local"], growth_efolds=fit["efolds"],
                         growth_rate_spread=fit["growth_rate_spread"], t_window=fit["t_window"],
                         growth_fit_residual=fit["residual"],
                         growth_status="; ".join(fit["warnings"]) or "clean")
            if twin is None and thermal_seeded(scene):  # a restart: the twin is not rerun
                attrs["growth_status"] = "; ".join(
                    ["a thermal start read without its unseeded twin (a restart does not rerun "
                     "it): the rate is the seed's and the thermal noise's together"]
                    + ([] if attrs["growth_status"] == "clean" else [attrs["growth_status"]]))
    lines = _surface_tension_lines(scene, result, attrs)
    path = io.write_run(out, scene, result, attrs)
    if figure is not None:
        plot_run(io.read_run(path), figure)
    print(f"  wall time {wall:.1f} s ({wall / max(1, n_steps - step0) * 1e3:.2f} ms/step); "
          f"wrote {path}" + (f" and {figure}" if figure is not None else ""))
    if "growth_rate" in attrs:
        th = attrs["growth_rate_theory"]
        if twin is not None:
            print("  growth rate of the seeded run less its unseeded twin (|a - a_twin|, a the "
                  "seed's cos phase of v_y), not of one run's mode amplitude; fitted within "
                  f"{TWIN_MAX_RESIDUAL:.0%} rms:")
        print(f"  growth rate, mode amplitude : {attrs['growth_rate']:.4f} ± "
              f"{attrs['growth_rate_spread']:.4f}  (exponential phase t = {attrs['t_window'][0]:.0f}–"
              f"{attrs['t_window'][1]:.0f}, {attrs['growth_efolds']:.1f} e-folds; ± = change as it "
              "ends earlier or starts later)")
        print(f"  local rate at its end       : {attrs['growth_rate_local']:.4f}")
        if twin is None:  # √KE mixes every mode, the thermal noise's too
            print(f"  growth rate, sqrt(KE)       : {attrs['growth_rate_kinetic']:.4f}")
        print(f"  linear theory of this scene : {th:.4f}  (measured/theory - 1 = "
              f"{attrs['growth_rate'] / th - 1:+.1%})")
        print(f"  classical sqrt(A g k)       : {attrs['growth_rate_classical']:.4f}; "
              f"the paper measured 0.033")
        if "growth_rate_pair_sigma" in scene.theory:
            th_s = scene.theory["growth_rate_pair_sigma"]
            print(f"  theory at the pair law's static sigma {scene.theory['sigma_static']:.4f} : {th_s:.4f}  "
                  + (f"(measured/theory - 1 = {attrs['growth_rate'] / th_s - 1:+.1%})" if th_s > 0
                     else "(a stable interface at this sigma: the mode should not grow)"))
        if attrs["growth_status"] != "clean":
            print(f"  caution: {attrs['growth_status']}")
    elif "growth_status" in attrs:
        print(f"  growth rate: not measured, {attrs['growth_status']}")
        print(f"  linear theory of this scene : {attrs['growth_rate_theory']:.4f}")
    for line in lines:
        print(line)
    for caveat in scene.theory.get("caveats", ()):
        print(f"  theory caveat: {caveat}")
    return 0


def _sigma_name(theory: dict) -> str:
    s = f"sigma = {theory['sigma']:.4g}"
    if "sigma_static" in theory:
        s += (f" (the pair law's static sigma: square gradient {theory['sigma_static_gradient']:+.4f}, "
              f"unlike pairs {theory['sigma_static_cross']:+.4f}"
              + (")" if theory["sigma"] == theory["sigma_static"] else ", plus CSF)"))
    return s


def _surface_tension_lines(scene, result, attrs) -> list:
    """The surface-tension scenes' measurement against their theory (added to ``attrs``): the
    drop's pressure jump (grid + pair virial, mean over the snapshots of the run's second half)
    against σ/R; the capillary wave's ω (standing-wave fit) against the theory's at σ."""
    import numpy as np

    from . import record
    from .diagnostics import fit_standing_wave
    from .surface_tension import drop_pressure_jump
    from .theory.surface_tension import sigma_from_frequency

    th = scene.theory
    if scene.name == "laplace-drop":
        t_end = float(result.snapshots[-1]["t"])
        snaps = [s for s in result.snapshots if "state" in s and s["t"] >= 0.5 * t_end]
        jumps = [drop_pressure_jump(scene, record.restore_state(scene.state, s["state"])) for s in snaps]
        mean = {k: float(np.mean([j[k] for j in jumps])) for k in ("grid", "pair", "total")}
        attrs.update(pressure_jump=mean["total"], pressure_jump_grid=mean["grid"],
                     pressure_jump_pair=mean["pair"], pressure_jump_theory=th["pressure_jump"])
        R = float(scene.settings["radius"])
        return [f"  pressure jump, grid + pair  : {mean['total']:.4g}  (grid p + B_z^2/8pi {mean['grid']:+.4g}, "
                f"pair virial {mean['pair']:+.4g}; mean of {len(snaps)} snapshots, t = "
                f"{snaps[0]['t']:.0f}-{snaps[-1]['t']:.0f})",
                f"  theory sigma/R              : {th['pressure_jump']:.4g} at {_sigma_name(th)}  "
                f"(measured/theory - 1 = {mean['total'] / th['pressure_jump'] - 1:+.1%}; "
                f"sigma from the jump {mean['total'] * R:.4g})"]
    if scene.name == "capillary-wave" and th.get("frequency", 0) > 0:
        d = result.diagnostics
        t, a = np.asarray(d["t"]), np.asarray(d["mode_amplitude"])
        if len(t) < 8 or (t[-1] - t[0]) * th["frequency"] < math.pi:
            return [f"  frequency: not measured, the run spans less than half a period "
                    f"(theory {th['frequency']:.4g}: run to t >= {math.pi / th['frequency']:.0f})"]
        fit = fit_standing_wave(t, a, th["frequency"])
        k = 2 * math.pi * scene.mode / scene.config.grid.lx
        sigma = sigma_from_frequency(fit["frequency"], k, th["mu"], th["density_jump"], scene.settings["g"])
        attrs.update(frequency=fit["frequency"], frequency_damping=fit["damping"],
                     frequency_fit_residual=fit["residual"], frequency_theory=th["frequency"],
                     sigma_from_frequency=sigma)
        return [f"  frequency, |A cos(wt+p)| e^-lt : {fit['frequency']:.4g}  (damping {fit['damping']:.2g}, "
                f"misfit {fit['residual']:.1%} over {fit['periods']:.1f} periods)",
                f"  theory at {_sigma_name(th)} : {th['frequency']:.4g} (compressible "
                f"{th['frequency_compressible']:.4g}; measured/theory - 1 = "
                f"{fit['frequency'] / th['frequency'] - 1:+.1%}; sigma from the frequency {sigma:.4g})"]
    return []


def _plot(args) -> int:
    from . import io
    from .plot import plot_run

    out = args.out or os.path.splitext(args.file)[0] + ".png"
    try:
        run = io.read_run(args.file)
    except ValueError as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    print(plot_run(run, out))
    return 0


def _convert(args) -> int:
    from .openpmd import convert

    try:
        path = convert(args.file, args.out)
    except (ValueError, OSError) as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    print(f"wrote the openPMD layout into {path} and {os.path.splitext(path)[0]}.pmd")
    return 0


def _theory(args) -> int:
    from . import theory

    theory.main(pm_tops=(theory.DEFAULT_PM_TOP,) if args.pm_top is None else (args.pm_top,))
    return 0


def parse_vary(scene_name: str, fn, items) -> dict:
    """``["g=0.03,0.05", "mode=1,2"]`` → ``{"g": [0.03, 0.05], "mode": [1, 2]}``, each value typed
    like ``--set``."""
    out = {}
    for item in items or []:
        if "=" not in item:
            raise ValueError(f"--vary expects NAME=V1,V2,...; got {item!r}.")
        name, text = item.split("=", 1)
        values = [parse_sets(scene_name, fn, [f"{name}={v}"]) for v in text.split(",") if v.strip()]
        if not values:
            raise ValueError(f"--vary {name} needs at least one value.")
        key = next(iter(values[0]))
        if key in out:
            raise ValueError(f"--vary {key} is given twice.")
        out[key] = [v[key] for v in values]
    if not out:
        raise ValueError("give at least one --vary NAME=V1,V2,...")
    return out


def _use_every_core(args) -> bool:
    """Before any JAX operation, one host device per core, so that the members (of a sweep, of a
    fit) run one stream per core. Only where the process is the command's own, or --devices asks:
    an in-process call (a notebook, a test) keeps its caller's devices. False (and the error
    printed) for a bad --devices."""
    from . import sweep

    if args.devices is not None or getattr(args, "own_process", False):
        try:
            sweep.use_every_core(args.devices)
        except ValueError as err:
            print(f"error: --{err}", file=sys.stderr)
            return False
    return True


def _sweep(args) -> int:
    from . import io, sweep
    from .plot import plot_sweep
    from .scenes import SCENES

    if not _use_every_core(args):
        return 2
    if args.scene not in SCENES:
        print(f"error: unknown scene {args.scene!r}; choose from {', '.join(SCENES)}.", file=sys.stderr)
        return 2
    fn = SCENES[args.scene]
    try:
        base = parse_sets(args.scene, fn, args.set)
        vary = parse_vary(args.scene, fn, args.vary)
        if overlap := set(base) & set(vary):
            raise ValueError(f"{', '.join(sorted(overlap))} given both in --set and --vary.")
        law = None
        if args.law_from is not None:  # --set, then --vary, on top of the fitted law
            law, base = _law_from(args.law_from, args.scene, base)
            base = {k: v for k, v in base.items() if k not in vary}
        if args.steps is not None and args.t_end is not None:
            raise ValueError("give --t-end or --steps, not both.")
        t_end = DEFAULT_T_END.get(args.scene, 50.0) if args.t_end is None else args.t_end
        if not t_end > 0 or (args.steps is not None and args.steps <= 0):
            raise ValueError("--t-end and --steps must be > 0.")
        every = args.save_every

        def n_steps(scene):  # the same end time for every member, whatever its dt
            n = args.steps if args.steps is not None else max(1, round(t_end / float(scene.params.dt)))
            return every * math.ceil(n / every)

        members = sweep.grid(**vary)
        scenes = sweep.build_scenes(fn, members, base)  # every member refused or accepted first
    except ValueError as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    out = args.out or os.path.join("runs", f"{args.scene}-sweep.h5")
    figure = args.figure or os.path.splitext(out)[0] + ".png"
    groups = sweep.group_scenes(scenes, [n_steps(s) for s in scenes])
    import jax

    print(f"{args.scene}: sweep of {len(members)} members over {', '.join(vary)} in {len(groups)} "
          f"vmapped batch(es), sharded over {len(jax.devices())} device(s)")
    t0 = time.perf_counter()
    result = sweep.sweep(fn, members, n_steps, base=base, save_every=every, throw=False)
    wall = time.perf_counter() - t0
    extra = {} if law is None else {"law_from": json.dumps(law)}
    path = io.write_sweep(out, result, list(vary), {"wall_time_s": wall, "settings": json.dumps(base),
                                                     **extra})
    plot_sweep(io.read_sweep(path), figure)
    rates = result.growth_rates() if scenes[0].mode is not None else None
    for i, m in enumerate(members):
        line = "  " + ", ".join(f"{k} = {v}" for k, v in m.items())
        if not result.finite[i]:
            line += ": went non-finite"
        elif rates is not None and not math.isfinite(rates["growth_rate"][i]):
            line += f": no exponential phase (theory {rates['growth_rate_theory'][i]:.4f})"
        elif rates is not None:
            line += (f": growth rate {rates['growth_rate'][i]:.4f} ± {rates['growth_rate_spread'][i]:.4f}"
                     f", theory {rates['growth_rate_theory'][i]:.4f}")
        print(line)
    print(f"  wall time {wall:.1f} s; wrote {path} and {figure}")
    return 0


def _parse_list(text: str, kind, flag: str) -> list:
    try:
        return [kind(v) for v in text.split(",") if v.strip()]
    except ValueError:
        raise ValueError(f"{flag} expects a comma-separated list of {kind.__name__}; got {text!r}.") from None


def _fit(args) -> int:
    import jax

    from . import fit, io
    from .plot import plot_fit
    from .scenes import SCENES, scene_parameters

    if not _use_every_core(args):
        return 2
    if args.scene not in SCENES:
        print(f"error: unknown scene {args.scene!r}; choose from {', '.join(SCENES)}.", file=sys.stderr)
        return 2
    fn = SCENES[args.scene]
    if args.law == "liquid":
        return _fit_liquid(args, fn)
    try:
        base = parse_sets(args.scene, fn, args.set)
        if args.law != "none":
            if "short_range" not in scene_parameters(fn):
                raise ValueError(f"--law {args.law}: scene {args.scene} has no short-range force "
                                 "in this build; --law none fits g as a stand-in.")
            base["short_range"] = args.law
        if args.fit:
            names = _parse_list(args.fit, str, "--fit")
        elif args.law == "none":
            names = ["g"]
        else:  # two immiscible fluids: their tension is set by the unlike excess χ
            names = ["sr_cross"] if float(base.get("sr_cross", 0.0)) > 0 else ["sr_amplitude", "r_eq"]
        modes = _parse_list(args.modes, int, "--modes")
        start = {}
        for item in args.start or []:
            name, _, text = item.partition("=")
            start[name.strip()] = _parse_list(text, float, "--start")[0]
        if args.seeds < 1:
            raise ValueError(f"--seeds must be >= 1; got {args.seeds}.")
        if args.steps is not None and (args.steps <= 0 or args.steps % args.save_every):
            raise ValueError(f"--steps must be a positive multiple of --save-every ({args.save_every}).")
        seeds = [i / args.seeds for i in range(args.seeds)]  # sub-cell offsets of the loaded lattice
        out = args.out or os.path.join("runs", f"{args.scene}-fit.h5")
        figure = args.figure or os.path.splitext(out)[0] + ".png"
        print(f"{args.scene}: fitting {', '.join(names)} to the growth rates of modes "
              f"{', '.join(map(str, modes))} with sigma = {args.sigma_target:g} "
              f"({len(modes) * len(seeds)} runs of "
              + (f"{args.steps} steps" if args.steps else "5 e-folds of the slowest mode without tension")
              + f" per iteration, sharded over {len(jax.devices())} device(s))")
        t0 = time.perf_counter()
        result = fit.fit(fn, names, sigma_target=args.sigma_target, modes=modes, base=base, start=start,
                         n_steps=args.steps, save_every=args.save_every, seeds=seeds,
                         n_iter=args.iterations, method=args.method, learning_rate=args.learning_rate,
                         progress=lambda i, loss, v: print(
                             f"  {i:3d}  loss {loss:.3e}  " + "  ".join(f"{n} = {x:.5g}" for n, x in v.items()),
                             flush=True))
    except ValueError as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    wall = time.perf_counter() - t0
    scene = fn(**base)
    k_max = 2.0 * math.pi * (max(modes) + 0.5) / scene.config.grid.lx
    ks = [k_max * (i + 1) / 40 for i in range(40)]
    curves = {"k": ks}
    for key, sigma in (("gamma_sigma", args.sigma_target), ("gamma_0", 0.0)):
        curves[key] = [fit.target_growth_rates(scene, [k * scene.config.grid.lx / (2 * math.pi)], sigma)[0]
                       for k in ks]
    path = io.write_fit(out, result, {"scene": args.scene, "law": args.law, "wall_time_s": wall,
                                      "settings": json.dumps(base)}, curves)
    plot_fit(io.read_fit(path), figure)
    for m, gt, g0, gf in zip(result.modes, result.gamma_target, result.gamma_start, result.gamma_fitted,
                             strict=True):
        print(f"  m = {m}: target {gt:.4f}, start {g0:.4f}, fitted {gf:.4f} ({gf / gt - 1:+.1%})")
    print("  fitted: " + ", ".join(f"{n} = {v:.5g}" for n, v in result.fitted.items()))
    print(f"  wall time {wall:.1f} s; wrote {path} and {figure}")
    return 0


def _fit_liquid(args, fn) -> int:
    """``jaxpic fit --law liquid`` (the default): the recommended liquid's χ fitted so that its
    running interface's σ (the virial route) is the target; writes the fit file and its figure."""
    from . import io, liquid_tension as lt
    from .plot import plot_cross_fit

    t0 = time.perf_counter()
    try:
        if args.scene != "rayleigh-taylor":
            raise ValueError(f"--law liquid fits on the rayleigh-taylor scene's flat interface; got "
                             f"{args.scene!r} (apply the fitted law to other scenes with --law-from).")
        unused = [opt for opt, value, default in (("--modes", args.modes, "1,2,3"), ("--steps", args.steps, None),
                                                  ("--method", args.method, "gauss-newton"))
                  if value != default]
        if unused:
            raise ValueError(f"{', '.join(unused)}: the growth-rate fit's, not the liquid's (it fits "
                             "sr_cross to the virial sigma of a flat interface); use --law NAME for a "
                             "growth-rate fit.")
        if args.fit and _parse_list(args.fit, str, "--fit") != ["sr_cross"]:
            raise ValueError(f"--fit {args.fit}: --law liquid fits sr_cross only (the unlike excess χ "
                             "sets the tension; the law's other knobs are the recommended liquid's).")
        sets = parse_sets(args.scene, fn, args.set)
        start = None
        for item in args.start or []:
            name, _, text = item.partition("=")
            if name.strip() != "sr_cross":
                raise ValueError(f"--start {item}: --law liquid fits sr_cross only.")
            start = _parse_list(text, float, "--start")[0]
        if float(sets.get("amplitude", 0.0)) != 0.0:
            raise ValueError("--set amplitude: the virial route needs a flat, unseeded interface (0).")
        base = lt.LIQUID_SCENE | lt.LIQUID_LAW | sets
        out = args.out or os.path.join("runs", f"{args.scene}-fit.h5")
        figure = args.figure or os.path.splitext(out)[0] + ".png"
        print(f"{args.scene}: fitting sr_cross of the recommended liquid ({base['short_range']} r_eq "
              f"{base['r_eq']:g}, A {base['sr_amplitude']:g}, T {base['sr_temperature']:g}, pressure "
              f"filter {base['pressure_filter']}) so that its flat running interface has sigma = "
              f"{args.sigma_target:g} (virial route, {args.t_avg:g} units per run after a "
              f"{base['sr_melt_time']:g}-unit melt; {base['nx']}x{base['ny']}, g = {base['g']:g})")
        result = lt.fit_liquid(fn, sigma_target=args.sigma_target, base=sets, start=start,
                               t_avg=args.t_avg, max_evals=args.iterations,
                               progress=lambda i, chi, r: print(
                                   f"  {i:3d}  sr_cross = {chi:.5g}  sigma = {r['sigma']:.5f} ± "
                                   f"{r['sigma_err']:.5f}  (T {r['temperature']:.3g})", flush=True))
    except ValueError as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    wall = time.perf_counter() - t0
    settings = {k: v for k, v in base.items() if k != "sr_cross"}
    path = io.write_cross_fit(out, result, {"scene": args.scene, "law": base["short_range"],
                                            "wall_time_s": wall, "settings": json.dumps(settings)})
    plot_cross_fit(io.read_fit(path), figure)
    i = min(range(len(result.history)), key=lambda j: abs(result.history[j] - result.fitted))
    print(f"  fitted: sr_cross = {result.fitted:.5g}, sigma {result.sigma[i]:.5f} ± {result.sigma_err[i]:.5f} "
          f"against {result.sigma_target:g}" + ("" if result.converged else
                                                  f" (NOT converged in {len(result.history)} runs)"))
    print(f"  wall time {wall:.1f} s; wrote {path} and {figure}; apply it with "
          f"jaxpic run SCENE --law-from {path}")
    return 0 if result.converged else 1


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="jaxpic", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    r = sub.add_parser("run", help="run a scene, write an HDF5 file and a figure")
    r.add_argument("scene", help="rayleigh-taylor, uniform-gas, sound-wave, magnetosonic-wave, alfven-wave, "
                   "capillary-wave, laplace-drop")
    r.add_argument("--out", help="HDF5 file (default runs/SCENE.h5)")
    r.add_argument("--figure", help="PNG file (default: beside --out)")
    r.add_argument("--no-figure", action="store_true",
                   help="write no PNG (batch runs; `jaxpic plot FILE.h5` draws it later)")
    r.add_argument("--t-end", type=float, help="simulated time (default per scene; RT: 100)")
    r.add_argument("--steps", type=int, help="number of steps instead of --t-end")
    r.add_argument("--set", action="append", metavar="NAME=VALUE", help="scene/physics parameter")
    r.add_argument("--save-every", type=int, help="steps between diagnostics (default 10); "
                   "--steps need not be a multiple: the last interval is the remainder")
    r.add_argument("--snapshot-every", type=int,
                   help="steps between snapshots (default: about 5 per run)")
    r.add_argument("--restart", metavar="FILE.h5",
                   help="continue the run in FILE from its last snapshot, to --steps/--t-end "
                        "(total from t = 0; default: the run's own end); writes to FILE unless "
                        "--out. --set may change only dt (a run that went non-finite goes on "
                        "from its last sound snapshot with the smaller dt)")
    r.add_argument("--law-from", metavar="FIT.h5",
                   help="take the pair law fitted by `jaxpic fit` (its short_range, r_eq, sr_* "
                        "knobs, the fitted values on top); --set still goes on top of it")
    r.add_argument("--force", action="store_true",
                   help="run past a refusal (a Courant number, an interface too near a wall, a "
                        "mode too short for the grid, ...) with a loud warning")
    r.add_argument("--checkpoint-every", type=float, default=60.0, metavar="SECONDS",
                   help="while running, rewrite the file at a snapshot this often (default 60 s)")
    r.add_argument("--no-progress", action="store_true", help="hide the progress bar")
    r.add_argument("--devices", type=int, help="run in slabs along x over this many devices "
                   "(jaxpic.slabs; on a CPU, that many host devices; the adiabatic scheme, and the "
                   "incompressible one with --set solver=sor)")
    r.add_argument("--help-set", action="store_true",
                   help="list the scene's parameters with defaults, meanings and units")
    p = sub.add_parser("plot", help="draw the figure of a run file")
    p.add_argument("file")
    p.add_argument("--out")
    cv = sub.add_parser("convert", help="add the openPMD layout to a run file written before it")
    cv.add_argument("file", metavar="FILE.h5")
    cv.add_argument("--out", help="write the converted file here (default: FILE.h5 in place, atomically)")
    th = sub.add_parser("theory", help="print the linear-theory table of the paper's case")
    th.add_argument("--pm-top", type=float, help="magnetic pressure at the top wall (default 24)")
    sw = sub.add_parser("sweep", help="run a vmapped, device-sharded sweep of a scene's parameters")
    sw.add_argument("scene")
    sw.add_argument("--vary", action="append", metavar="NAME=V1,V2,...", help="a varied parameter "
                    "(several --vary make a grid of every combination)")
    sw.add_argument("--set", action="append", metavar="NAME=VALUE", help="a fixed parameter")
    sw.add_argument("--law-from", metavar="FIT.h5", help="take the pair law fitted by `jaxpic fit` "
                    "(as for run); --set and --vary go on top of it")
    sw.add_argument("--out", help="HDF5 file (default runs/SCENE-sweep.h5)")
    sw.add_argument("--figure", help="PNG file (default: beside --out)")
    sw.add_argument("--t-end", type=float, help="simulated time per member (default per scene)")
    sw.add_argument("--steps", type=int, help="steps per member instead of --t-end")
    sw.add_argument("--save-every", type=int, default=10, help="steps between diagnostics")
    sw.add_argument("--devices", type=int, help="on a CPU, host devices to shard the members over, "
                    "one stream each (default: every core this process may use, from the command "
                    "line; a caller's own devices from Python)")
    ft = sub.add_parser("fit", help="fit a pair law to a surface tension: the recommended liquid's χ by "
                        "its interface's virial sigma (default), or params by gradient to growth rates")
    ft.add_argument("scene")
    ft.add_argument("--law", default="liquid", help="liquid (default): the recommended pair liquid's "
                    "sr_cross fitted to the virial sigma of its running interface; a short-range law "
                    "name: a growth-rate fit by gradient; none: g fitted as a stand-in")
    ft.add_argument("--sigma-target", type=float, required=True, help="target surface tension")
    ft.add_argument("--modes", default="1,2,3", help="modes m to match (default 1,2,3)")
    ft.add_argument("--fit", help="params to fit, comma-separated (default: sr_cross for two fluids, "
                    "--set sr_cross=X > 0; else the law's amplitude and r_eq; g without a law)")
    ft.add_argument("--start", action="append", metavar="NAME=VALUE", help="starting value of a fitted param")
    ft.add_argument("--set", action="append", metavar="NAME=VALUE", help="scene parameter")
    ft.add_argument("--steps", type=int, help="steps per run (default: 5 e-folds of the slowest mode "
                    "without tension, so that each run passes its start's transient and reaches the "
                    "exponential phase)")
    ft.add_argument("--save-every", type=int, default=10, help="steps between samples")
    ft.add_argument("--seeds", type=int, default=2, help="loading seeds averaged per mode (default 2)")
    ft.add_argument("--iterations", type=int, default=20, help="steps (default 20; --law liquid: runs at most)")
    ft.add_argument("--t-avg", type=float, default=30.0, help="--law liquid: averaging time of each "
                    "run after its melt, Δ/c_s (default 30)")
    ft.add_argument("--method", default="gauss-newton", choices=["gauss-newton", "sgd"],
                    help="gauss-newton (default: Levenberg-Marquardt on the forward-mode Jacobian, a "
                    "handful of params) or sgd (optax gradient steps, reverse mode, any number)")
    ft.add_argument("--learning-rate", type=float, default=1.5, help="sgd: step on log(param) per unit gradient")
    ft.add_argument("--out", help="HDF5 file (default runs/SCENE-fit.h5)")
    ft.add_argument("--figure", help="PNG file (default: beside --out)")
    ft.add_argument("--devices", type=int, help="on a CPU, host devices to shard the runs (modes × "
                    "seeds) over, one stream each (default as for sweep: every core)")
    args = parser.parse_args(argv)
    args.own_process = argv is None  # the console script: the process is the command's alone
    if args.command in ("sweep", "fit") and args.save_every <= 0:
        parser.error("--save-every must be a positive integer")
    compilation_cache()
    return {"run": _run, "plot": _plot, "convert": _convert, "theory": _theory, "sweep": _sweep,
            "fit": _fit}[args.command](args)


if __name__ == "__main__":
    sys.exit(main())
