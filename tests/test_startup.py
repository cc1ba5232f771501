"""Start-up: what a new process imports, and the CLI's persistent compilation cache.

Each check runs in a fresh process, since what is tested is what ``import jaxpic`` and a run
pull in from nothing (this process has imported everything already). Nothing here is timed:
``benchmarks/startup.py`` measures the seconds."""

import json
import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SMALL = ["nx=16", "ny=16", "y_int=8", "y_size=2", "rho1=2", "rho2=6", "pm_top=6"]


def _python(code: str, tmp_path, **env) -> dict:
    """Run ``code`` in a new interpreter on this checkout, in ``tmp_path``, with ``env`` on top
    of this one's (``None``: unset); the JSON it prints after ``RESULT``."""
    full = dict(os.environ, PYTHONPATH=os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")]))
    for k, v in env.items():
        if v is None:
            full.pop(k, None)
        else:
            full[k] = v
    proc = subprocess.run([sys.executable, "-c", code], env=full, cwd=tmp_path, capture_output=True,
                          text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr[-3000:]
    return json.loads(proc.stdout.split("RESULT", 1)[1])


_RUN = """
import json, sys
import jaxpic
after_import = sorted(m for m in ("jax_md", "matplotlib", "scipy", "optax", "h5py") if m in sys.modules)
from jax import monitoring
compiles = []  # every XLA compile (the cache is empty: none is read back), by function name
monitoring.register_event_duration_secs_listener(lambda event, secs, **kw: compiles.append(
    kw["fun_name"]) if event == "/jax/core/compile/backend_compile_duration" else None)
from jaxpic import cli
code = cli.main(["run", "rayleigh-taylor", "--steps", "4", "--save-every", "2", "--no-progress",
                 "--out", "rt.h5"] + [a for s in {small} for a in ("--set", s)])
print("RESULT", json.dumps({{"code": code, "after_import": after_import, "compiles": compiles,
                             "jax_md_after_run": "jax_md" in sys.modules}}))
"""

# The XLA compiles of a short run without a pair force, from an empty cache, are most of its
# start. Measured: 10 (the scan; the scene build's density, seeded velocities and total
# pressure, one call each; six host-to-device conversions). Eager, the build's stencils and
# deposits compiled op by op, 73 in all (issue 21, item 6): more than 12 means that is back.
MAX_COMPILES = 12


def test_a_run_without_a_pair_force_never_imports_jax_md(tmp_path):
    # jax-md's package imports its neural-network and rigid-body modules, seconds of start-up
    # (issue 21, item 6): only a scene with a pair force may pay them. Also counts the run's XLA
    # compiles (``MAX_COMPILES``) and checks that the CLI's compilation cache is written where
    # JAXPIC_COMPILATION_CACHE says.
    cache = tmp_path / "xla"
    out = _python(_RUN.format(small=SMALL), tmp_path, JAXPIC_COMPILATION_CACHE=str(cache),
                  JAX_COMPILATION_CACHE_DIR=None, JAX_PERSISTENT_CACHE_MIN_COMPILE_TIME_SECS=None)
    assert out["code"] == 0
    assert out["after_import"] == ["h5py"]  # no jax_md, matplotlib, scipy or optax on import
    assert not out["jax_md_after_run"]
    assert (tmp_path / "rt.h5").exists() and (tmp_path / "rt.png").exists()
    compiles = out["compiles"]
    assert len(compiles) <= MAX_COMPILES, compiles
    assert compiles.count("jit(run_blocks)") == 1 and compiles.count("jit(density)") == 1, compiles
    assert "jit(<lambda>)" not in compiles  # the start's diagnostics: in the scan's
    written = {f.name.split("-")[0] for f in cache.iterdir()}  # the executables, by name
    assert {"jit_run_blocks", "jit_density", "jit_seeded_start"} <= written, written


_PAIRS = """
import json, sys
import numpy as np
import jaxpic
from jaxpic import neighbors
from jaxpic.scenes import rayleigh_taylor
scene = rayleigh_taylor(**{{k: float(v) for k, v in (s.split("=") for s in {small})}} | dict(
    nx=16, ny=16, short_range="soft", sr_coupling="direct", dtype="float64"))
spec, state = scene.config.sr_neighbors, scene.state
moved = state.x.at[:, 1].add(spec.skin)  # every particle past skin/2: a rebuild
nbrs = neighbors.update(spec, state.neighbors, moved)
unused = sorted(m for m in ("jax_md.rigid_body", "jax_md.nn", "jax_md.energy") if m in sys.modules)
import jax_md  # a user's own import after jaxpic's still reaches every module
absent = hasattr(jax_md, "no_such_module")  # an AttributeError, as for any module
print("RESULT", json.dumps({{"jax_md": "jax_md.partition" in sys.modules, "rebuilds": int(nbrs.rebuilds),
                             "overflowed": bool(neighbors.overflowed(nbrs)),
                             "pairs": int(np.sum(np.asarray(nbrs.idx) < len(moved))), "unused": unused,
                             "energy": callable(jax_md.energy.soft_sphere_pair), "absent": absent}}))
"""


def test_a_pair_force_scene_imports_jax_md_where_it_needs_it(tmp_path):
    # The functions that make, update and read a list import jax-md's partition themselves, from
    # nothing, and none of the modules its package __init__ would (rigid bodies and networks
    # compile on import); a later `import jax_md` still reaches them.
    out = _python(_PAIRS.format(small=SMALL), tmp_path)
    assert out["jax_md"] and out["rebuilds"] == 1 and not out["overflowed"] and out["pairs"] > 0
    assert out["unused"] == [] and out["energy"] and out["absent"] is False


_CACHE = """
import json, os
import jax
from jaxpic import cli
out = {}
for name, env in (("default", {}), ("named", {"JAXPIC_COMPILATION_CACHE": "mine"}),
                  ("jax's own", {"JAX_COMPILATION_CACHE_DIR": "theirs"}),
                  ("off", {"JAXPIC_COMPILATION_CACHE": "0", "JAX_COMPILATION_CACHE_DIR": "theirs"})):
    for k in ("JAXPIC_COMPILATION_CACHE", "JAX_COMPILATION_CACHE_DIR"):
        os.environ.pop(k, None)
    os.environ.update(env)
    jax.config.update("jax_enable_compilation_cache", True)
    jax.config.update("jax_compilation_cache_dir", None)
    out[name] = [cli.compilation_cache(), jax.config.jax_enable_compilation_cache,
                 jax.config.jax_persistent_cache_min_compile_time_secs]
os.environ.pop("JAXPIC_COMPILATION_CACHE"), os.environ.pop("JAX_COMPILATION_CACHE_DIR")
jax.config.update("jax_compilation_cache_dir", "set-in-python")
out["jax.config"] = [cli.compilation_cache()]
print("RESULT", json.dumps(out))
"""


def test_compilation_cache_directory_and_switch(tmp_path):
    out = _python(_CACHE, tmp_path, XDG_CACHE_HOME=str(tmp_path / "home-cache"),
                  JAX_COMPILATION_CACHE_DIR=None, JAXPIC_COMPILATION_CACHE=None,
                  JAX_PERSISTENT_CACHE_MIN_COMPILE_TIME_SECS=None)
    assert out["default"] == [str(tmp_path / "home-cache" / "jaxpic" / "xla"), True, 0.0]
    assert out["named"][0] == "mine" and out["jax's own"][0] == "theirs"
    assert out["jax.config"][0] == "set-in-python"
    assert out["off"][:2] == [None, False]  # off even where JAX_COMPILATION_CACHE_DIR is set
