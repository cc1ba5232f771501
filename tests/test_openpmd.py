"""The openPMD layout of a run file: the standard's validator finds nothing, and openPMD-viewer
(through each backend) and openPMD-api read back the code's own arrays."""

import os

import h5py
import numpy as np
import openpmd_api
import pytest
from openpmd_validator.check_h5 import check_file
from openpmd_viewer import OpenPMDTimeSeries

from jaxpic import cli, io, openpmd
from jaxpic.record import Result, snapshot
from jaxpic.simulate import simulate

pytestmark = pytest.mark.xdist_group("openpmd")  # the module fixture's files, built once

SMALL = dict(nx=16, ny=16, y_int=8.0, y_size=2.0, rho1=2.0, rho2=6.0, pm_top=6.0, dtype="float64")
BACKENDS = ("h5py", "openpmd-api")
SHIFT = 0.375  # a grid offset X of the energy scheme, put in its snapshot


def _start_only(scene, **state) -> Result:
    """The scene's start as a one-snapshot run (the layout reads snapshots; no step compiled)."""
    snap = snapshot(scene.config, scene.state)
    snap["state"] |= state
    return Result(diagnostics={"t": np.zeros(1)}, snapshots=[snap], state=scene.state)


@pytest.fixture(scope="module")
def files(tmp_path_factory, small_rt):
    from jaxpic.scenes import rayleigh_taylor

    root = tmp_path_factory.mktemp("openpmd")
    out = {}
    result = simulate(small_rt, 4, save_every=2, snapshot_every=2, progress=False)
    out["rt"] = io.write_run(root / "rt.h5", small_rt, result, {"complete": True})
    inc = rayleigh_taylor(scheme="incompressible", **SMALL)
    out["incompressible"] = io.write_run(root / "inc.h5", inc, _start_only(inc), {
        "unit_length": 1e-3, "unit_time": 2.0, "unit_mass": 3.0})
    energy = rayleigh_taylor(forces="energy", shape="tsc", nu=0.5, nu_order=3, **SMALL)
    out["energy"] = io.write_run(root / "energy.h5", energy,
                                 _start_only(energy, grid_shift=np.asarray(SHIFT)))
    pair = rayleigh_taylor(short_range="soft", r_eq=1.5, sr_amplitude=0.05, sr_cross=1.2, **SMALL)
    out["two_species"] = io.write_run(root / "pair.h5", pair, _start_only(pair))
    old = root / "old.h5"  # a file as written before the layout: no /data, a bool flag, no .pmd
    io.write_run(old, small_rt, result, {"complete": True})
    with h5py.File(old, "r+") as f:
        del f["data"]
        for key in [k for k in f.attrs if k in ("openPMD", "openPMDextension", "basePath")]:
            del f.attrs[key]
        f.attrs["complete"] = True
    os.remove(root / "old.pmd")
    out["old"] = str(old)
    return out


@pytest.mark.parametrize("name", ["rt", "incompressible", "energy", "two_species", "converted"])
def test_validator_finds_no_error_and_no_warning(files, name, tmp_path, capsys):
    path = files.get(name)
    if name == "converted":
        assert cli.main(["convert", files["old"], "--out", str(tmp_path / "new.h5")]) == 0
        path = tmp_path / "new.h5"
    errors, warnings = check_file(str(path))
    assert (errors, warnings) == (0, 0), capsys.readouterr().out


def _state(path):
    with h5py.File(path, "r") as f:
        return {int(g.attrs["step"]): {k: v[()] for k, v in g["state"].items() if isinstance(v, h5py.Dataset)}
                | {"density": g["density"][()], "t": float(g.attrs["t"])}
                for g in f["snapshots"].values()}


@pytest.mark.parametrize("backend", BACKENDS)
def test_viewer_reads_back_the_code_arrays(files, backend):
    snaps = _state(files["rt"])
    ts = OpenPMDTimeSeries(files["rt"], check_all_files=False, backend=backend)
    assert list(ts.iterations) == sorted(snaps) == [0, 2, 4]
    np.testing.assert_array_equal(ts.t, [snaps[s]["t"] for s in sorted(snaps)])
    assert sorted(ts.avail_species) == ["heavy", "light"] and sorted(ts.avail_fields) == ["B", "density"]
    for step, s in snaps.items():
        seen = []
        for species in ts.avail_species:
            x, y, vx, vy, ids = ts.get_particle(["x", "y", "velocity/x", "velocity/y", "id"],
                                                species=species, iteration=step)
            ids = ids.astype(int)
            np.testing.assert_array_equal(np.stack([x, y], 1), s["x"][ids])
            np.testing.assert_array_equal(np.stack([vx, vy], 1), s["v"][ids])
            seen.append(ids)
        np.testing.assert_array_equal(np.sort(np.concatenate(seen)), np.arange(len(s["x"])))
        heavy = ts.get_particle(["id"], species="heavy", iteration=step)[0].astype(int)
        assert np.all(snaps[0]["x"][heavy, 1] > SMALL["y_int"])  # loaded above the interface
        rho, info = ts.get_field("density", iteration=step)
        np.testing.assert_array_equal(rho, s["density"])
        bz, binfo = ts.get_field("B", "z", iteration=step)
        np.testing.assert_array_equal(bz, s["b"][0])
        for meta in (info, binfo):
            assert (meta.dx, meta.dy) == (1.0, 1.0) and meta.axes == {0: "x", 1: "y"}
            np.testing.assert_array_equal(meta.x, np.arange(16.0))
            np.testing.assert_array_equal(meta.y, np.arange(17.0))


@pytest.mark.parametrize("backend", BACKENDS)
def test_viewer_reads_cell_centred_pressure_shifted_grid_and_units(files, backend):
    ts = OpenPMDTimeSeries(files["incompressible"], check_all_files=False, backend=backend)
    p, info = ts.get_field("pressure", iteration=0)
    with h5py.File(files["incompressible"], "r") as f:
        np.testing.assert_array_equal(p, f["snapshots/00000000/state/pressure"][()] * 3.0 / 2.0**2)
        rho_si = f["data/0/meshes/density"].attrs["unitSI"]
        assert f["data/0/particles/heavy/velocity/x"].attrs["unitSI"] == pytest.approx(1e-3 / 2.0)
    assert p.shape == (16, 16) and rho_si == pytest.approx(3.0 / 1e-6)  # M L^-2: per area in 2D
    np.testing.assert_allclose(info.x, (np.arange(16) + 0.5) * 1e-3)  # cell centres, in metres
    np.testing.assert_allclose(info.y, (np.arange(16) + 0.5) * 1e-3)
    ts = OpenPMDTimeSeries(files["energy"], check_all_files=False, backend=backend)
    _, binfo = ts.get_field("B", "z", iteration=0)
    _, rinfo = ts.get_field("density", iteration=0)
    np.testing.assert_array_equal(binfo.x, np.arange(16) + SHIFT)  # B_z is deposited at x_p − X
    np.testing.assert_array_equal(rinfo.x, np.arange(16.0))  # the snapshot's density is not


def test_openpmd_api_opens_the_pmd_file(files):
    pmd = os.path.splitext(files["rt"])[0] + ".pmd"
    with open(pmd) as f:
        text = f.read()
    assert text == "rt.h5\n"
    series = openpmd_api.Series(os.path.join(os.path.dirname(pmd), text.strip()),
                                openpmd_api.Access.read_only)
    mesh = series.iterations[4].meshes["density"][openpmd_api.Mesh_Record_Component.SCALAR]
    data = mesh.load_chunk()
    series.flush()
    np.testing.assert_array_equal(data, _state(files["rt"])[4]["density"])


def test_convert_is_atomic_and_keeps_the_run(files, tmp_path, monkeypatch):
    old = tmp_path / "old.h5"
    old.write_bytes(open(files["old"], "rb").read())
    before = old.read_bytes()

    def broken(f, **_):
        raise RuntimeError("disk full")

    monkeypatch.setattr(openpmd, "add_layout", broken)
    with pytest.raises(RuntimeError):
        openpmd.convert(old)
    assert old.read_bytes() == before and sorted(os.listdir(tmp_path)) == ["old.h5"]
    monkeypatch.undo()
    assert openpmd.convert(old) == str(old) and (tmp_path / "old.pmd").read_text() == "old.h5\n"
    a, b = io.read_run(files["old"]), io.read_run(old)
    assert b["attrs"]["complete"] is True
    for key, value in a["diagnostics"].items():
        np.testing.assert_array_equal(b["diagnostics"][key], value)
    # the layout stores no particle or field twice: its metadata alone (groups, attributes, the
    # views' mappings: < 100 kB an iteration, whatever the particle count) is added
    assert os.path.getsize(old) - len(before) < 100_000 * 3
    with h5py.File(old, "r") as f:
        assert f["data/4/particles/heavy/position/x"].is_virtual and f["data/4/meshes/B/z"].is_virtual
        assert f["data/4/meshes/density"] == f["snapshots/00000004/density"]  # a hard link
    sweep = tmp_path / "sweep.h5"
    with h5py.File(sweep, "w") as f:
        f.attrs["kind"] = "sweep"
    with pytest.raises(ValueError, match="not a jaxpic run file"):
        openpmd.convert(sweep)


def test_reference_scales_are_set_apart_from_the_scene():
    units, rest = cli.split_units(["unit_length=2e-6", "g=0.1", "unit-mass=3"])
    assert units == {"unit_length": 2e-6, "unit_mass": 3.0} and rest == ["g=0.1"]
    with pytest.raises(ValueError, match="unit_time must be a finite number > 0"):
        cli.split_units(["unit_time=-1"])
