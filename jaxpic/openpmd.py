"""The openPMD 1.1.0 layout of a run file: the same snapshots as a series that the particle-in-cell
community's tools read (openPMD-viewer, openPMD-api, ParaView's openPMD reader, yt).

A run file holds it beside its own groups (``/diagnostics``, ``/equilibrium``, ``/snapshots``,
the JSON attributes), which stay as they are for ``read_run``, ``--restart`` and ``jaxpic plot``.
``add_layout`` builds it from what the file already holds, so the writer (``jaxpic.io.write_run``)
and ``convert`` (a file written before this layout) make the same thing::

    /                         openPMD = "1.1.0", openPMDextension = 0 (the base standard),
                              basePath = iterationFormat = "/data/%T/", groupBased,
                              meshesPath = "meshes/", particlesPath = "particles/",
                              software, softwareVersion, author, date, comment (the code units);
                              unit_length, unit_time, unit_mass (the reference scales, below)
    /data/<step>/             time, dt, timeUnitSI (unpadded step, one per /snapshots/<step>)
        meshes/density        ρ on the nodes [nx, ny + 1]: a hard link to /snapshots/<step>/density
        meshes/B/{x,y,z}      the components the scene has, views of state/b
        meshes/pressure       the incompressible scheme's p^{n−1+θ} at the cell centres [nx, ny],
                              position (0.5, 0.5): a hard link to state/pressure
        particles/<species>/  position/{x,y}, positionOffset/{x,y} (constant 0), velocity/{x,y},
                              weighting (constant 1), mass (constant 1), id, particlePatches

Nothing is stored twice: meshes are hard links, and the per-axis particle records (openPMD keeps
one 1-D array per component; the state keeps ``x`` ``[n, 2]``) are HDF5 virtual datasets that read
the columns of ``/snapshots/<step>/state/x`` and ``v`` in place (source file ``"."``, the file itself,
so a renamed or copied file still resolves them).

Species: a scene with two fluids gets one species each, otherwise one species ``fluid``. Two
fluids are the pair law's labels (``state/species``) or, for the row-loaded scenes with an
interface at ``y_int`` (Rayleigh–Taylor, capillary wave), the two fluids as loaded: particle i
belongs to the fluid it was loaded in, which is fixed (particles are never reordered), so ``id``
(its index in the state) is stable across snapshots and restarts. The upper fluid is ``heavy`` and
the lower ``light`` when their densities say so, else ``upper``/``lower``; other labelled scenes get
``fluid0``/``fluid1`` by label.

Units. Every record carries its true ``unitDimension`` (powers of length, mass, time, current,
temperature, amount, luminous intensity). The code's units are the cell size Δ, the sound crossing
time Δ/c_s, and the mass of one particle; in 2D a density is a mass per area (M L⁻²) and a pressure
a force per length (M T⁻²). B is in the code's Gaussian-type unit, B²/8π a (2D) pressure, so
its dimension is M^½ T⁻¹ (no current: a Gaussian field). ``unitSI`` of each record converts to SI
from three reference scales, ``unit_length`` (m per Δ), ``unit_time`` (s per Δ/c_s) and
``unit_mass`` (kg per particle), root attributes, 1 unless ``jaxpic run --set unit_length=…`` gave
them: a value times its ``unitSI`` is in SI. With the defaults every ``unitSI`` is 1 and a reader
sees the code's numbers.
"""

from __future__ import annotations

import datetime
import getpass
import json
import os
import shutil

import h5py
import numpy as np

from ._atomic import replaced

VERSION = "1.1.0"
BASE_PATH = "/data/%T/"
MESHES, PARTICLES = "meshes/", "particles/"

# The reference scales: name → (default, meaning). ``--set NAME=VALUE`` on ``jaxpic run``.
UNITS = {"unit_length": (1.0, "m per cell size Δ (openPMD unitSI of lengths)"),
         "unit_time": (1.0, "s per sound crossing time Δ/c_s (openPMD timeUnitSI)"),
         "unit_mass": (1.0, "kg per particle (openPMD unitSI of masses)")}

COMMENT = ("jaxpic code units: length = cell size, time = sound crossing time of a cell, mass = one "
           "particle; 2D: density per area, pressure per length, B Gaussian-type (B^2/8pi a "
           "pressure). Multiply by unitSI (gridUnitSI, timeUnitSI) for SI, from the reference "
           "scales unit_length, unit_time, unit_mass.")


def _bytes(text: str) -> np.bytes_:
    """A fixed-length byte string: what openPMD readers take for a string attribute."""
    return np.bytes_(text.encode("ascii"))


def _dimension(length=0.0, mass=0.0, time=0.0) -> np.ndarray:
    """openPMD ``unitDimension``: powers of (L, M, T, I, θ, N, J)."""
    return np.array([length, mass, time, 0.0, 0.0, 0.0, 0.0], np.float64)


def reference_scales(attrs) -> dict:
    """``{unit_length, unit_time, unit_mass}`` from a file's root attributes (defaults 1)."""
    return {k: float(attrs.get(k, default)) for k, (default, _) in UNITS.items()}


def _quantities(scales: dict) -> dict:
    """name → (unitDimension, unitSI) of every quantity the layout writes."""
    L, T, M = scales["unit_length"], scales["unit_time"], scales["unit_mass"]
    return {"length": (_dimension(1), L), "velocity": (_dimension(1, 0, -1), L / T),
            "mass": (_dimension(0, 1), M), "density": (_dimension(-2, 1), M / L**2),
            "pressure": (_dimension(0, 1, -2), M / T**2),
            "B": (_dimension(0, 0.5, -1), np.sqrt(M) / T), "none": (_dimension(), 1.0)}


def _json(attrs, key) -> dict:
    value = attrs.get(key)
    return {} if value is None else json.loads(value)


def _record(obj, quantity, quantities, time_offset=0.0):
    dim, _ = quantities[quantity]
    obj.attrs["unitDimension"] = dim
    obj.attrs["timeOffset"] = np.float64(time_offset)


def _component(obj, quantity, quantities, **extra):
    obj.attrs["unitSI"] = np.float64(quantities[quantity][1])
    for key, value in extra.items():
        obj.attrs[key] = value


def _constant(group, name, value, n, quantity, quantities):
    """A constant record component: ``value`` for all ``n`` particles, no data stored."""
    g = group.create_group(name)
    g.attrs["value"] = np.float64(value)
    g.attrs["shape"] = np.array([n], np.uint64)
    _component(g, quantity, quantities)
    return g


def _runs(index: np.ndarray) -> list[tuple[int, int]]:
    """Sorted particle indices as contiguous ``[start, stop)`` runs (the virtual mapping's pieces)."""
    if len(index) == 0:
        return []
    breaks = np.flatnonzero(np.diff(index) != 1) + 1
    starts = np.concatenate([[0], breaks])
    stops = np.concatenate([breaks, [len(index)]])
    return [(int(index[a]), int(index[b - 1]) + 1) for a, b in zip(starts, stops, strict=True)]


def _column(group, name, source, column, runs):
    """A virtual 1-D dataset: ``source[rows, column]`` over ``runs``, read in place."""
    n = sum(b - a for a, b in runs)
    layout = h5py.VirtualLayout(shape=(n,), dtype=source.dtype)
    src = h5py.VirtualSource(".", source.name, shape=source.shape, dtype=source.dtype)
    at = 0
    for a, b in runs:
        layout[at:at + b - a] = src[a:b, column]
        at += b - a
    return group.create_virtual_dataset(name, layout)


def _plane(group, name, source, index):
    """A virtual 2-D dataset: ``source[index]`` (one field component), read in place."""
    layout = h5py.VirtualLayout(shape=source.shape[1:], dtype=source.dtype)
    layout[...] = h5py.VirtualSource(".", source.name, shape=source.shape, dtype=source.dtype)[index]
    return group.create_virtual_dataset(name, layout)


def fluids(settings: dict, labels: np.ndarray | None, n: int) -> list[tuple[str, np.ndarray]]:
    """``[(species name, sorted particle indices)]``: one per fluid where a scene has two, else
    ``[("fluid", all)]``.

    Args:
        settings: the run's scene settings (JSON attribute ``settings``).
        labels: the pair law's fluid label of each particle ``[n]`` (``state/species``), or ``None``.
        n: the number of particles.
    """
    upper = None
    if labels is not None:
        upper = np.asarray(labels) > 0.5
    elif {"nx", "ny", "rho1", "rho2", "y_int", "y_size", "n_row"} <= set(settings):
        from .grid import Grid
        from .scenes.rayleigh_taylor import hex_loader, row_loader

        grid = Grid(int(settings["nx"]), int(settings["ny"]))
        if settings.get("loader") == "hex":
            x0, _ = hex_loader(grid, settings["rho1"], settings["rho2"], settings["y_int"], settings["y_size"])
        else:
            x0, _ = row_loader(grid, settings["rho1"], settings["rho2"], settings["y_int"],
                               settings["y_size"], settings["n_row"])
        if len(x0) == n:  # the loaded fluids (a scene that loads otherwise has one species)
            upper = x0[:, 1] > settings["y_int"]
    if upper is None:
        return [("fluid", np.arange(n))]
    if "y_int" in settings and "rho1" in settings and "rho2" in settings:
        lo, hi = float(settings["rho1"]), float(settings["rho2"])
        names = ("light", "heavy") if hi > lo else ("heavy", "light") if lo > hi else ("lower", "upper")
    else:
        names = ("fluid0", "fluid1")
    return [(names[0], np.flatnonzero(~upper)), (names[1], np.flatnonzero(upper))]


def add_layout(f: h5py.File, *, date: datetime.datetime | None = None) -> None:
    """Add the openPMD series to an open run file (mode ``"w"`` or ``"r+"``), from its snapshots
    and attributes; a layout already there is replaced.

    Args:
        f: a run file (``jaxpic.io.write_run``'s layout; snapshots without ``state/`` are read
            from their ``positions``, ``velocities`` and ``b``).
        date: the series' ``date`` (default: now, local time).
    """
    if "data" in f:
        del f["data"]
    settings, config, params = _json(f.attrs, "settings"), _json(f.attrs, "config"), _json(f.attrs, "params")
    scales = reference_scales(f.attrs)
    for key, value in scales.items():
        f.attrs[key] = np.float64(value)
    q = _quantities(scales)
    _root(f, date)
    _plain_flags(f)
    scheme = config.get("scheme", settings.get("scheme", "adiabatic"))
    dt = float(params.get("dt", settings.get("dt", 0.0)))
    theta = float(params.get("theta", 0.5))
    # When the leapfrog's velocity and the projection's pressure are defined, relative to t^n.
    v_offset = -theta * dt if scheme == "incompressible" else -0.5 * dt
    p_offset = (theta - 1.0) * dt
    field = str(config.get("field", ""))
    ids = {}  # species → its id dataset, stored once and hard-linked into every iteration
    loaded = None
    nx, ny = int(config.get("nx", settings.get("nx"))), int(config.get("ny", settings.get("ny")))
    for name in sorted(f.get("snapshots", {})):
        snap = f["snapshots"][name]
        step = int(snap.attrs["step"])
        it = f.create_group(f"data/{step}")
        it.attrs["time"] = np.float64(snap.attrs["t"])
        it.attrs["dt"] = np.float64(dt)
        it.attrs["timeUnitSI"] = np.float64(scales["unit_time"])
        state = snap["state"] if "state" in snap else None
        shift = float(state["grid_shift"][()]) if state is not None and "grid_shift" in state else 0.0
        meshes = it.create_group(MESHES)
        if "density" in snap:
            meshes["density"] = snap["density"]
            _mesh(meshes["density"], "density", q, scales)
            _component(meshes["density"], "density", q, position=np.zeros(2))
        b = state["b"] if state is not None and "b" in state else snap.get("b")
        if b is not None and field:
            g = meshes.create_group("B")
            _mesh(g, "B", q, scales, offset=(shift, 0.0))  # deposited at x_p − X: nodes at i + X
            for i, axis in enumerate(field):
                _component(_plane(g, axis, b, i), "B", q, position=np.zeros(2))
        pressure = state["pressure"] if state is not None and "pressure" in state else snap.get("pressure")
        if pressure is not None:
            meshes["pressure"] = pressure
            _mesh(meshes["pressure"], "pressure", q, scales, time_offset=p_offset)
            _component(meshes["pressure"], "pressure", q, position=np.full(2, 0.5))
        x = state["x"] if state is not None else snap["positions"]
        v = state["v"] if state is not None else snap["velocities"]
        labels = state["species"][()] if state is not None and "species" in state else None
        if labels is not None:
            split = fluids(settings, labels, x.shape[0])
        else:  # the loaded fluids are the same in every snapshot
            loaded = loaded or fluids(settings, None, x.shape[0])
            split = loaded
        particles = it.create_group(PARTICLES)
        for species, index in split:
            _species(particles.create_group(species), x, v, index, q, v_offset, (nx, ny), ids)


def _root(f, date):
    from . import __version__

    now = (date or datetime.datetime.now().astimezone())
    try:
        author = os.environ.get("JAXPIC_AUTHOR") or getpass.getuser()
    except (KeyError, OSError):  # no user name in this environment
        author = "unknown"
    for key, value in (("openPMD", VERSION), ("basePath", BASE_PATH), ("iterationFormat", BASE_PATH),
                       ("iterationEncoding", "groupBased"), ("meshesPath", MESHES),
                       ("particlesPath", PARTICLES), ("software", "jaxpic"),
                       ("softwareVersion", __version__), ("author", author),
                       ("date", now.strftime("%Y-%m-%d %H:%M:%S %z")), ("comment", COMMENT)):
        f.attrs[key] = _bytes(value)
    f.attrs["openPMDextension"] = np.uint32(0)


def _plain_flags(f):
    """Root flags (``complete``) as ``uint8`` 0/1: openPMD-api (so ParaView) refuses to open a
    file with h5py's boolean, an HDF5 enumeration. ``jaxpic.io.read_run`` reads them as bools."""
    for key in list(f.attrs):
        if f.attrs.get_id(key).get_type().get_class() == h5py.h5t.ENUM:
            f.attrs[key] = np.uint8(bool(f.attrs[key]))


def _mesh(obj, quantity, q, scales, offset=(0.0, 0.0), time_offset=0.0):
    """A mesh record's attributes: 2D Cartesian, C order (x, y), spacing one cell."""
    _record(obj, quantity, q, time_offset)
    obj.attrs["geometry"] = _bytes("cartesian")
    obj.attrs["dataOrder"] = _bytes("C")
    obj.attrs["axisLabels"] = np.array([b"x", b"y"])
    obj.attrs["gridSpacing"] = np.ones(2)
    obj.attrs["gridGlobalOffset"] = np.asarray(offset, np.float64)
    obj.attrs["gridUnitSI"] = np.float64(scales["unit_length"])


def _species(g, x, v, index, q, v_offset, extent, ids):
    n, runs = len(index), _runs(index)
    for record, source, quantity, offset in (("position", x, "length", 0.0),
                                             ("velocity", v, "velocity", v_offset)):
        r = g.create_group(record)
        _record(r, quantity, q, offset)
        for column, axis in enumerate("xy"):
            _component(_column(r, axis, source, column, runs), quantity, q)
    r = g.create_group("positionOffset")
    _record(r, "length", q)
    for axis in "xy":
        _constant(r, axis, 0.0, n, "length", q)
    _record(_constant(g, "weighting", 1.0, n, "none", q), "none", q)
    _record(_constant(g, "mass", 1.0, n, "mass", q), "mass", q)
    name = g.name.rsplit("/", 1)[-1]
    if name in ids and np.array_equal(ids[name][()], index):
        g["id"] = ids[name]
    else:
        ids[name] = g.create_dataset("id", data=np.asarray(index, np.uint64), compression="gzip",
                                     shuffle=True)
        _record(ids[name], "none", q)
        _component(ids[name], "none", q)
    patches = g.create_group("particlePatches")  # one patch: the whole domain
    for name, value in (("numParticles", n), ("numParticlesOffset", 0)):
        d = patches.create_dataset(name, data=np.array([value], np.uint64))
        _component(d, "none", q)
    for name, values in (("offset", (0.0, 0.0)), ("extent", extent)):
        r = patches.create_group(name)
        _record(r, "length", q)
        for axis, value in zip("xy", values, strict=True):
            _component(r.create_dataset(axis, data=np.array([value], np.float64)), "length", q)


def write_pmd(h5_path) -> str:
    """Write ``NAME.pmd`` beside ``NAME.h5``: one line, the series' file name (relative to it), as
    ParaView's openPMD reader takes it; whole or absent, like every write. Returns its path."""
    h5_path = os.fspath(h5_path)
    path = os.path.splitext(h5_path)[0] + ".pmd"
    with replaced(path, ".pmd") as tmp, open(tmp, "w") as out:
        out.write(os.path.basename(h5_path) + "\n")
    return path


def convert(path, out=None) -> str:
    """Add the openPMD layout to a run file written before it (or rewrite it), atomically: the
    file is copied beside the target, the layout added there, and the copy renamed into place.
    Writes the ``.pmd`` beside it too. Returns the path written (``out``, default ``path``).

    Raises:
        ValueError: ``path`` is not an HDF5 file, or not a jaxpic run file (no ``/snapshots``).
    """
    path = os.fspath(path)
    out = os.fspath(out or path)
    if not (os.path.isfile(path) and h5py.is_hdf5(path)):
        raise ValueError(f"{path!r}: no such HDF5 run file.")
    with h5py.File(path, "r") as f:
        if "snapshots" not in f or "settings" not in f.attrs:
            raise ValueError(f"{path} is not a jaxpic run file (no /snapshots and settings); "
                             "sweep and fit files have no particles to convert.")
    with replaced(out, ".h5") as tmp:
        shutil.copyfile(path, tmp)
        with h5py.File(tmp, "r+") as f:
            add_layout(f)
    write_pmd(out)
    return out
