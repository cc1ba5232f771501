"""HDF5 output: a run's diagnostics, equilibrium, snapshots, config and parameters in one file.

Layout::

    /            attrs: scene, growth_rate, growth_rate_theory, settings (JSON), params (JSON),
                 config (JSON), jaxpic_version
    /diagnostics/<name>          [n_saved] series (t, kinetic_energy, …, mode_amplitude)
    /equilibrium/{y, density, pressure, bz, total_pressure}   gridded row profiles at t = 0
    /snapshots/<step>/{positions, velocities, density, b, pressure}   attrs: step, t
                 (b where the scene has a field; pressure, at the cell centres, where the
                 scheme has one: the incompressible scheme)
    /snapshots/<step>/state/<leaf>   every leaf of the state (x, v, b, t, step, …) for restarts;
                                     positions, velocities and b are hard links to state/x, v, b
    /data/<step>/…   the same snapshots as an openPMD 1.1.0 series (``jaxpic.openpmd``), and
                     NAME.pmd beside NAME.h5 for ParaView

A write is whole or absent: the file is written beside the target and renamed into place.
"""

from __future__ import annotations

import contextlib
import json
import os
from collections.abc import Sequence

import h5py
import numpy as np

from . import openpmd
from ._atomic import replaced


def _jsonable(tree) -> str:
    return json.dumps({k: (v.item() if hasattr(v, "item") else v) for k, v in tree.items()}, sort_keys=True)


def params_dict(params) -> dict:
    """Scalar parameters of a scheme's params as Python floats. A nested parameter module (the
    short-range law's ``sr``, the CSF's ``csf``) contributes its own fields by their names
    (``sr_amplitude``, ``r_eq``, ``sigma``, …, the names ``--set`` takes); ``None`` ones are left out."""
    import dataclasses

    out = {}
    for f in dataclasses.fields(params):
        value = getattr(params, f.name)
        if value is None:
            continue
        if dataclasses.is_dataclass(value):
            inner = params_dict(value)
            clash = set(inner) & set(out)
            if clash:
                raise ValueError(f"params_dict: nested {f.name!r} repeats {sorted(clash)}.")
            out |= inner
        else:
            out[f.name] = float(value)
    return out


def _plain(value):
    """A JSON-able form of a static config value (an enum by its value, anything odd by str)."""
    value = getattr(value, "value", value)
    return value if isinstance(value, (str, int, float, bool, type(None), tuple, list)) else str(value)


def config_dict(config) -> dict:
    """The static configuration as JSON-able values: grid size, shape, and every other field."""
    import dataclasses

    out = {"scheme_class": type(config).__name__, **config.describe()}
    for f in dataclasses.fields(config):
        value = getattr(config, f.name)
        if f.name == "grid":
            out |= {"nx": value.nx, "ny": value.ny}
        elif dataclasses.is_dataclass(value):  # nested static choices (CSF, neighbour list)
            out |= {f"{f.name}_{g.name}": _plain(getattr(value, g.name))
                    for g in dataclasses.fields(value)}
        else:
            out[f.name] = _plain(value)
    return out


def write_run(path, scene, result, attrs: dict | None = None) -> str:
    """Write ``scene`` and its ``simulate`` result to ``path`` atomically; returns the path."""
    from . import __version__

    path = os.fspath(path)
    with atomic_h5(path) as f:
        f.attrs["scene"] = scene.name
        f.attrs["jaxpic_version"] = __version__
        f.attrs["settings"] = json.dumps(scene.settings, sort_keys=True)
        f.attrs["params"] = _jsonable(params_dict(scene.params))
        f.attrs["config"] = json.dumps(config_dict(scene.config), sort_keys=True)
        f.attrs["theory"] = _jsonable(scene.theory)
        for key, value in (attrs or {}).items():
            f.attrs[key] = value
        d = f.create_group("diagnostics")
        for key, value in result.diagnostics.items():
            d.create_dataset(key, data=np.asarray(value))
        if scene.equilibrium is not None:
            e = f.create_group("equilibrium")
            for key, value in scene.equilibrium.items():
                e.create_dataset(key, data=np.asarray(value))
        s = f.create_group("snapshots")
        for snap in result.snapshots:
            _write_snapshot(s.create_group(f"{snap['step']:08d}"), snap)
        openpmd.add_layout(f)  # the same snapshots as an openPMD series, stored once
    openpmd.write_pmd(path)
    return path


# Snapshot names that are the state's own leaves: stored once, under state/, and linked.
_LINKS = {"positions": "state/x", "velocities": "state/v", "b": "state/b"}


def _write_snapshot(g, snap: dict):
    g.attrs["step"], g.attrs["t"] = snap["step"], snap["t"]
    for name, value in snap.get("state", {}).items():
        g.create_dataset(f"state/{name}", data=value,
                         **({"compression": "gzip", "compression_opts": 4} if np.ndim(value) else {}))
    for key, value in snap.items():
        if key in ("step", "t", "state") or value is None:
            continue
        if key in _LINKS and _LINKS[key] in g:
            g[key] = g[_LINKS[key]]  # a hard link: one copy on disk
        else:
            g.create_dataset(key, data=value, compression="gzip", compression_opts=4)


def _read_group(g) -> dict:
    return {k: (_read_group(v) if isinstance(v, h5py.Group) else v[()]) for k, v in g.items()}


def _flatten(tree: dict, prefix: str = "") -> dict:
    out = {}
    for k, v in tree.items():
        if isinstance(v, dict):
            out.update(_flatten(v, f"{prefix}{k}/"))
        else:
            out[f"{prefix}{k}"] = v
    return out


def read_run(path) -> dict:
    """Read a run file back: ``{"attrs", "diagnostics", "equilibrium", "snapshots"}`` as NumPy.

    Raises:
        ValueError: naming ``path``, when there is no such file or it is not HDF5.
    """
    if not os.path.isfile(path):
        raise ValueError(f"{path!r}: no such run file.")
    if not h5py.is_hdf5(path):
        raise ValueError(f"{path!r} is not an HDF5 run file.")
    with h5py.File(path, "r") as f:
        out = {"attrs": dict(f.attrs),
               "diagnostics": {k: v[()] for k, v in f["diagnostics"].items()},
               "equilibrium": {k: v[()] for k, v in f["equilibrium"].items()} if "equilibrium" in f else None,
               "snapshots": []}
        for name in sorted(f["snapshots"]):
            g = f["snapshots"][name]
            snap = _read_group(g)
            if "state" in snap:
                snap["state"] = _flatten(snap["state"])
            snap.update(step=int(g.attrs["step"]), t=float(g.attrs["t"]))
            out["snapshots"].append(snap)
    for key in ("settings", "params", "config", "theory"):
        if key in out["attrs"]:
            out["attrs"][key] = json.loads(out["attrs"][key])
    if "complete" in out["attrs"]:  # stored as uint8 0/1 for openPMD readers (jaxpic.openpmd)
        out["attrs"]["complete"] = bool(out["attrs"]["complete"])
    return out


@contextlib.contextmanager
def atomic_h5(path):
    """``with atomic_h5(path) as f:`` an open ``h5py.File`` that appears at ``path`` only when the
    block completes; on any error nothing is left behind (the ``write_run`` contract)."""
    with replaced(path, ".h5") as tmp, h5py.File(tmp, "w") as f:
        yield f


def write_sweep(path, result, varied: Sequence[str], attrs: dict | None = None) -> str:
    """Write a ``jaxpic.sweep.SweepResult`` atomically; returns the path.

    Layout::

        /                 attrs: scene, kind = "sweep", varied (JSON list), jaxpic_version, …
        /sweep/<NAME>     [B] value of each varied parameter per member
        /sweep/finite     [B] False where a member went non-finite
        /sweep/growth_rate, growth_rate_theory, growth_rate_spread    [B] (seeded scenes; NaN
                          where no growth was measured)
        /members/<i>/diagnostics/<name>   member i's series; attrs settings, params, theory (JSON)
    """
    from . import __version__

    with atomic_h5(path) as f:
        f.attrs["scene"] = result.scenes[0].name
        f.attrs["kind"] = "sweep"
        f.attrs["jaxpic_version"] = __version__
        f.attrs["varied"] = json.dumps(list(varied))
        for key, value in (attrs or {}).items():
            f.attrs[key] = value
        s = f.create_group("sweep")
        for name in varied:
            s.create_dataset(name, data=result.values(name))
        s.create_dataset("finite", data=result.finite)
        if result.scenes[0].mode is not None:
            for key, value in result.growth_rates().items():
                s.create_dataset(key, data=value)
        m = f.create_group("members")
        for i, (scene, diag) in enumerate(zip(result.scenes, result.diagnostics, strict=True)):
            g = m.create_group(f"{i:04d}")
            g.attrs["settings"] = json.dumps(scene.settings, sort_keys=True)
            g.attrs["params"] = _jsonable(params_dict(scene.params))
            g.attrs["theory"] = _jsonable(scene.theory)
            d = g.create_group("diagnostics")
            for key, value in diag.items():
                d.create_dataset(key, data=np.asarray(value))
    return os.fspath(path)


def read_sweep(path) -> dict:
    """Read a sweep file back: ``{"attrs", "sweep", "members"}`` (members: list of dicts with
    ``settings``, ``params``, ``theory``, ``diagnostics``)."""
    with h5py.File(path, "r") as f:
        out = {"attrs": dict(f.attrs), "sweep": {k: v[()] for k, v in f["sweep"].items()},
               "members": []}
        for name in sorted(f["members"]):
            g = f["members"][name]
            member = {k: json.loads(g.attrs[k]) for k in ("settings", "params", "theory")}
            member["diagnostics"] = {k: v[()] for k, v in g["diagnostics"].items()}
            out["members"].append(member)
    out["attrs"]["varied"] = json.loads(out["attrs"]["varied"])
    return out


def write_fit(path, result, attrs: dict | None = None, curves: dict | None = None) -> str:
    """Write a ``jaxpic.fit.FitResult`` atomically; returns the path.

    Layout::

        /                    attrs: kind = "fit", names (JSON), method, sigma_target, window, t_window, …
        /fit/loss            [≤ n_iter + 1] loss of each accepted step
        /fit/params/<name>   [len(loss)] each fitted param along the way (attrs start, fitted)
        /fit/modes, k, gamma_target, gamma_start, gamma_fitted, gamma_seed_spread    [M]
        /curves/<name>       optional dense curves (e.g. the target γ_σ(k)) for the figure
    """
    from . import __version__

    with atomic_h5(path) as f:
        f.attrs["kind"] = "fit"
        f.attrs["jaxpic_version"] = __version__
        f.attrs["names"] = json.dumps(result.names)
        f.attrs["method"] = result.method
        f.attrs["sigma_target"] = result.sigma_target
        f.attrs["window"], f.attrs["t_window"] = result.window, result.t_window
        for key, value in (attrs or {}).items():
            f.attrs[key] = value
        g = f.create_group("fit")
        g.create_dataset("loss", data=result.loss)
        p = g.create_group("params")
        for name in result.names:
            d = p.create_dataset(name, data=result.history[name])
            d.attrs["start"], d.attrs["fitted"] = result.start[name], result.fitted[name]
        for key in ("modes", "k", "gamma_target", "gamma_start", "gamma_fitted", "gamma_seed_spread"):
            g.create_dataset(key, data=np.asarray(getattr(result, key)))
        c = f.create_group("curves")
        for key, value in (curves or {}).items():
            c.create_dataset(key, data=np.asarray(value))
    return os.fspath(path)


def write_cross_fit(path, result, attrs: dict | None = None) -> str:
    """Write a ``jaxpic.liquid_tension.CrossFit`` (the virial-route fit of a liquid's χ)
    atomically, in the fit layout that ``read_fit`` and ``--law-from`` read; returns the path.

    Layout::

        /                    attrs: kind = "fit", route = "virial", names, method, sigma_target,
                             converged, temperature, …
        /fit/loss            [evals] (σ/σ_target − 1)² of each run
        /fit/sigma, sigma_err [evals] the measured σ of each run and its standard error
        /fit/params/<name>   [evals] χ of each run (attrs start, fitted)
        /curves              empty (no growth-rate curves on this route)
    """
    from . import __version__

    with atomic_h5(path) as f:
        f.attrs["kind"] = "fit"
        f.attrs["route"] = "virial"
        f.attrs["jaxpic_version"] = __version__
        f.attrs["names"] = json.dumps([result.name])
        f.attrs["method"] = "root find on the running interface's virial sigma"
        f.attrs["sigma_target"] = result.sigma_target
        f.attrs["converged"] = result.converged
        f.attrs["temperature"] = result.temperature
        for key, value in (attrs or {}).items():
            f.attrs[key] = value
        g = f.create_group("fit")
        g.create_dataset("loss", data=(result.sigma / result.sigma_target - 1.0) ** 2)
        g.create_dataset("sigma", data=result.sigma)
        g.create_dataset("sigma_err", data=result.sigma_err)
        d = g.create_group("params").create_dataset(result.name, data=result.history)
        d.attrs["start"], d.attrs["fitted"] = result.start, result.fitted
        f.create_group("curves")
    return os.fspath(path)


def read_fit(path) -> dict:
    """Read a fit file back: ``{"attrs", "fit", "params", "fitted", "curves"}`` as NumPy."""
    with h5py.File(path, "r") as f:
        out = {"attrs": dict(f.attrs),
               "fit": {k: v[()] for k, v in f["fit"].items() if k != "params"},
               "params": {k: v[()] for k, v in f["fit/params"].items()},
               "fitted": {k: float(v.attrs["fitted"]) for k, v in f["fit/params"].items()},
               "curves": {k: v[()] for k, v in f["curves"].items()}}
    out["attrs"]["names"] = json.loads(out["attrs"]["names"])
    return out
