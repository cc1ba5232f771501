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
