"""Shared test set-up: float64 available, strict rank promotion, one compilation cache for the
run, small shared scenes."""

import os
import shutil
import tempfile

import jax
import pytest

jax.config.update("jax_enable_x64", True)
jax.config.update("jax_numpy_rank_promotion", "raise")

_CACHE = "JAX_COMPILATION_CACHE_DIR"
_MIN_TIME = "JAX_PERSISTENT_CACHE_MIN_COMPILE_TIME_SECS"


def pytest_configure(config):
    # Most of the suite's time is XLA compilation, and much of it is compiled twice: by both
    # xdist workers, by the notebooks' kernels and the sharding test's subprocess (each a fresh
    # process that imports jax-md, which alone compiles ~130 small ops), and by tests that build
    # the same run under a new jit. One persistent cache for the whole run, in a fresh temporary
    # directory (so nothing carries over between runs), lets each executable be compiled once.
    # The first process makes it and hands it on through the environment (workers, kernels and
    # subprocesses inherit it); it also removes it at the end. A cache the user set is kept.
    if _CACHE not in os.environ:
        os.environ[_CACHE] = tempfile.mkdtemp(prefix="jaxpic-test-xla-cache-")
        os.environ[_MIN_TIME] = "0"  # the small ones too: jax-md's, the eager ops of scene set-up
        config._jaxpic_cache_dir = os.environ[_CACHE]
    jax.config.update("jax_compilation_cache_dir", os.environ[_CACHE])
    if _MIN_TIME in os.environ:
        jax.config.update("jax_persistent_cache_min_compile_time_secs", float(os.environ[_MIN_TIME]))


def pytest_unconfigure(config):
    made = getattr(config, "_jaxpic_cache_dir", None)
    if made is not None:
        shutil.rmtree(made, ignore_errors=True)


@pytest.fixture(scope="session")
def small_rt():
    """A small Rayleigh–Taylor scene (16 x 16 cells, float64) shared by the quick tests."""
    from jaxpic.scenes import rayleigh_taylor

    return rayleigh_taylor(nx=16, ny=16, y_int=8.0, y_size=2.0, rho1=2.0, rho2=6.0, pm_top=6.0,
                           dtype="float64")


@pytest.fixture(scope="session")
def run_steps():
    """``run(config, state, params, length, record=None) -> (state, records)``: ``length`` steps
    of ``config.step`` in one jitted ``lax.scan``, ``record(config, params, state)`` stacked after
    each step (``None``: nothing). Compiled once per ``(config, length, record)`` for the whole
    session, so the tests that share a static config share its compile (dt and the law's
    numbers are params: changing them does not recompile)."""
    cache = {}

    def run(config, state, params, length, record=None):
        key = (config, length, record)
        if key not in cache:
            def scan(state, params):
                def body(s, _):
                    s = config.step(s, params)
                    return s, None if record is None else record(config, params, s)

                return jax.lax.scan(body, state, None, length=length)

            cache[key] = jax.jit(scan)
        return cache[key](state, params)

    return run


def pytest_collection_modifyitems(config, items):
    # Longest first, for the two xdist workers (pyproject: --dist loadgroup), which take the
    # next unit of work in this order as they run dry: the run ends about when its last long
    # test started plus its length, so the long ones go first, side by side, and the many short
    # ones fill in behind them. The long ones are marked slow; the notebooks and the
    # paper-scale groups, the longest measured, lead. The sort is stable: otherwise the order
    # is the files'. A unit is one test, or the tests of one xdist_group: the tests that share
    # a module fixture are grouped (_group_module_fixtures), so that it is built once, on one
    # worker.
    _group_module_fixtures(items)

    def rank(item):
        if item.get_closest_marker("slow") is None:
            return 2
        return 0 if item.path.name in _LONGEST else 1

    items.sort(key=rank)


_LONGEST = ("test_notebooks.py", "test_energy_rayleigh_taylor.py", "test_sweep.py")


def _group_module_fixtures(items):
    """Put the tests that share a module-scoped fixture in one xdist_group, with the group a test
    already names: each module fixture is then built on one worker only (ungrouped, loadgroup
    hands its tests to both workers, and each builds it). Groups are the connected components
    of tests and the module fixtures and explicit groups they use."""
    parent = {}

    def find(a):
        while parent.setdefault(a, a) != a:
            a = parent[a]
        return a

    links = {}
    for item in items:
        defs = item._fixtureinfo.name2fixturedefs
        nodes = [("fixture", item.path.name, name) for name in item.fixturenames
                 if defs.get(name) and defs[name][-1].scope == "module"]
        nodes += [("group", m.args[0] if m.args else m.kwargs.get("name", "default"))
                  for m in item.iter_markers("xdist_group")]
        links[item] = nodes
        for a, b in zip(nodes, nodes[1:]):
            parent[find(a)] = find(b)
    names = {}
    for item, nodes in links.items():
        if not nodes:
            continue
        root = find(nodes[0])
        if root not in names:  # an explicit group's name if it has one, else its first fixture's
            members = [n for n in parent if find(n) == root]
            named = sorted(n[1] for n in members if n[0] == "group")
            names[root] = named[0] if named else f"{root[1]}::{root[2]}"
        if not any(m.args[:1] == (names[root],) for m in item.iter_markers("xdist_group")):
            item.add_marker(pytest.mark.xdist_group(names[root]))
