"""The sorted-cell neighbour list (``jaxpic.sorted_neighbors``, the default OrderedSparse builder)
against jax-md's: the same pairs and forces on an RT state late in a run, overflow flagged and
reallocated, the d₁ + d₂ rebuild trigger inside a scanned step, and no pair missed."""

import pathlib

import jax
import jax.numpy as jnp
import numpy as np
import pytest
from scipy.spatial import cKDTree

from jaxpic import neighbors as nb
from jaxpic.forces import short_range as sr

ROUND_OFF = 1e-12
DATA = pathlib.Path(__file__).parent / "data" / "rt_late_positions.npz"


@pytest.fixture(scope="module")
def late():
    """5,571 particles of the clean RT run (soft, direct, balanced, dt 0.1) at t = 80, past
    saturation: the strip x < 16 of the 64 x 64 scene, taken as periodic in x with lx = 16."""
    data = np.load(DATA)
    x = jnp.asarray(data["x"], jnp.float64)
    p = sr.make_short_range_params(jnp.float64)
    specs = {b: nb.NeighborSpec(lx=float(data["lx"]), ly=float(data["ly"]),
                                r_cut=float(sr.cutoff("soft", p)), skin=0.3,
                                format=nb.Format.ORDERED, builder=b) for b in nb.BUILDERS}
    return x, p, specs


def _pairs(idx, n):
    idx = np.asarray(idx)
    valid = idx[1] < n
    return set(map(tuple, np.sort(idx[:, valid].T, axis=1)))


def _within(spec, x, r):
    """Every pair closer than ``r`` at ``x`` (x periodic, y walled), by scipy's k-d tree."""
    x = np.asarray(x, np.float64)
    x = np.stack([np.mod(x[:, 0], spec.lx), x[:, 1]], axis=1)
    tree = cKDTree(x, boxsize=[spec.lx, spec.ly + 10.0 * spec.r_list])
    return set(map(tuple, np.sort(tree.query_pairs(r, output_type="ndarray"), axis=1)))


def test_sorted_list_has_jax_mds_pairs_and_forces_late_in_an_rt_run(late):
    x, p, specs = late
    n = x.shape[0]
    new, old = nb.allocate(specs["sorted"], x), nb.allocate(specs["jax_md"], x)
    assert new.cell_capacity is None and old.cell_capacity is not None
    assert not nb.overflowed(new) and not nb.overflowed(old)
    pairs = _pairs(new.idx, n)
    assert len(pairs) == int(np.sum(np.asarray(new.idx)[1] < n))  # each pair once
    assert pairs == _pairs(old.idx, n)
    disp = nb.periodic_x(specs["sorted"].lx)
    width = max(new.capacity, old.capacity)  # one compiled force for both lists
    pad = lambda idx: jnp.pad(idx, ((0, 0), (0, width - idx.shape[1])), constant_values=n)  # noqa: E731
    force = jax.jit(lambda idx: sr.neighbor_accelerations("soft", p, x, idx, disp, dense=False,
                                                          ordered=True))
    a_new, a_old = force(pad(new.idx)), force(pad(old.idx))
    np.testing.assert_allclose(a_new, a_old, rtol=0, atol=ROUND_OFF * float(jnp.max(jnp.abs(a_old))))


def test_a_full_sorted_list_sets_the_flag_and_reallocation_restores_every_pair(late):
    x, p, specs = late
    spec = specs["sorted"]
    nbrs = nb.allocate(spec, x)
    squeezed = x.at[:, 1].multiply(0.7)  # 1/0.7 the density: more candidates than slots
    full = nb.update(spec, nbrs, squeezed)
    assert int(full.rebuilds) == 1 and bool(nb.overflowed(full))
    bigger = nb.reallocate(spec, full, squeezed)
    assert not nb.overflowed(bigger) and bigger.capacity >= nbrs.capacity * 3 // 2
    assert _pairs(bigger.idx, x.shape[0]) == _within(spec, squeezed, spec.r_list)


def test_one_rebuild_inside_a_scanned_step_and_no_pair_missed(late):
    # The late RT particles drift at 0.005 cells a step in random directions and one of them at
    # 0.06: jax-md's trigger (any particle past skin/2 = 0.15) would rebuild at step 3; d1 + d2
    # passes the skin 0.3 first at step 5 (0.30 + 0.025; step 4 gives 0.24 + 0.02). In a
    # lax.scan the list must count exactly that one rebuild, and at every step hold every pair
    # within the cut-off.
    x0, p, specs = late
    spec = specs["sorted"]
    n = x0.shape[0]
    v = jax.random.normal(jax.random.PRNGKey(1), (n, 2), jnp.float64)
    v = 0.005 * v / jnp.linalg.norm(v, axis=1, keepdims=True)
    v = v.at[0].set([0.06, 0.0])
    at = lambda k: (x0 + k * v).at[:, 1].set(jnp.clip(x0[:, 1] + k * v[:, 1], 0.0, spec.ly))  # noqa: E731

    @jax.jit
    def run(nbrs):
        def body(nbrs, k):
            nbrs = nb.update(spec, nbrs, at(k))
            return nbrs, (nbrs.idx, nbrs.rebuilds)

        return jax.lax.scan(body, nbrs, jnp.arange(1, 7, dtype=jnp.float64))

    nbrs, (idx, rebuilds) = run(nb.allocate(spec, x0))
    np.testing.assert_array_equal(rebuilds, [0, 0, 0, 0, 1, 1])
    assert not nb.overflowed(nbrs)
    for k in range(6):
        assert _within(spec, at(k + 1.0), spec.r_cut) <= _pairs(idx[k], n)


def test_the_sorted_builder_is_refused_for_other_formats():
    with pytest.raises(ValueError, match="OrderedSparse"):
        nb.NeighborSpec(lx=6.0, ly=5.0, r_cut=0.5, skin=0.2, format=nb.Format.DENSE, builder="sorted")
    with pytest.raises(ValueError, match="builder"):
        nb.NeighborSpec(lx=6.0, ly=5.0, r_cut=0.5, skin=0.2, builder="verlet")
    assert nb.NeighborSpec(lx=6.0, ly=5.0, r_cut=0.5, skin=0.2).strategy == "jax_md"
