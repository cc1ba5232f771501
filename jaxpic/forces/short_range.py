"""Short-range pair forces (paper step 4, eq. 3), written as potentials U(r) with a cut-off.

Forces come from ``jax.grad`` of the pair potential, so every law is conservative and its
potential energy (the paper's Fig. 3) is exact. Laws (``LAWS``; the choice is static config, the
numbers are differentiable ``ShortRangeParams``):

* ``"paper"`` — eq. 26, F = A sin(π r/r_eq) r̂ for r < 2 r_eq, i.e.
  U(r) = A (r_eq/π)(cos(π r/r_eq) − 1). Repulsive below r_eq, attractive out to 2 r_eq, well
  depth 2 A r_eq/π. Its repulsion vanishes at r → 0 and U(0) = U(2 r_eq) = 0: the barrier is no
  higher than the well is deep, so two particles with any kinetic energy can pass through each
  other.
* ``"lj"`` — Lennard-Jones with its minimum at r_eq, U = ε[(r_eq/r)¹² − 2(r_eq/r)⁶], force-shifted
  so that U and F both vanish at the cut-off r_c = ``sr_cut`` r_eq (a hard core; the shift
  moves the zero of the force slightly, to 1.0013 r_eq at sr_cut = 2: ``equilibrium_distance``).
* ``"poly"`` — a compact polynomial with finite short-range repulsion and longer-range
  attraction, U = ε' (a s⁴ − b s³), s = 1 − r/r_c, of the kind used for particle surface tension:
  C² at the cut-off r_c = ``sr_cut`` r_eq, minimum exactly at r_eq, finite U(0) well above the
  well.
* ``"soft"`` — purely repulsive, U = ε (1 − r/r_eq)² inside r_eq (DPD's conservative force);
  its stiffness U″ jumps to zero at the cut-off.
* ``"cubic"`` — purely repulsive, U = ε (1 − r/r_eq)³ inside r_eq: C² at the cut-off, so small
  displacements get a linear answer (the two-fluid law that the docs recommend).

Every law has the same well depth ε = 2 A r_eq/π as eq. 26 at the same amplitude A, so the
amplitude means the same thing across laws (the "lj" well is a little shallower after the shift).

**Two fluids.** A scene may label each particle with its fluid, c_p = 0 (light) or 1 (heavy),
and give unlike pairs an excess χ = ``sr_cross``: U_pq = (1 + χ (c_p − c_q)²) U(r). With χ > 0
the fluids are immiscible: an interface between them costs energy, a surface tension that needs
no attraction (the way dissipative particle dynamics makes two liquids immiscible, Groot &
Warren 1997), so the purely repulsive ``"soft"`` and ``"cubic"`` laws get one without a spinodal.

Layers (jax-md style): ``pair_potential(law, r, p)`` for one distance; ``pair_energy`` /
``pair_force`` for one displacement vector dr = x_i − x_j; ``brute_force_*`` over all pairs (the
reference); ``neighbor_*`` over a jax-md neighbour list (``jaxpic.neighbors``).

Units: lengths in Δ, U in c_s² (per unit particle mass), accelerations in c_s²/Δ.
"""

from __future__ import annotations

import abc
import math
from collections.abc import Callable

import equinox as eqx
import jax
import jax.numpy as jnp
from jaxtyping import Array, Float, Int

class ShortRangeParams(eqx.Module):
    """Differentiable parameters of a pair law (scalars).

    Args:
        sr_amplitude: A of eq. 26 (the paper's is 1), c_s²/Δ: the force scale; every law's well
            depth is 2 A r_eq/π.
        r_eq: the pair's equilibrium distance (the zero of the force), Δ.
        sr_cut: cut-off in units of r_eq for ``"lj"`` and ``"poly"`` (eq. 26's is 2, fixed;
            ``"soft"`` is cut at r_eq).
        sr_cross: χ, the excess of an unlike pair's potential over a like pair's (two-fluid
            scenes; ignored where the particles carry no fluid label).
    """

    sr_amplitude: Float[Array, ""]
    r_eq: Float[Array, ""]
    sr_cut: Float[Array, ""]
    sr_cross: Float[Array, ""]


def make_short_range_params(dtype, *, sr_amplitude=1.0, r_eq=math.sqrt(2.0 / 12.3),
                            sr_cut=2.0, sr_cross=0.0) -> ShortRangeParams:
    """``ShortRangeParams`` of one dtype, checked: amplitude ≥ 0, r_eq > 0, sr_cut > 1, χ ≥ 0."""
    for name, value, ok, allowed in (("sr_amplitude", sr_amplitude, sr_amplitude >= 0, ">= 0"),
                                     ("r_eq", r_eq, r_eq > 0, "> 0 (cells)"),
                                     ("sr_cut", sr_cut, sr_cut > 1.0, "> 1 (units of r_eq)"),
                                     ("sr_cross", sr_cross, sr_cross >= 0, ">= 0")):
        if not (math.isfinite(value) and ok):
            raise ValueError(f"{name} must be a finite number {allowed}; got {value!r}.")
    a = lambda v: jnp.asarray(v, dtype)  # noqa: E731
    return ShortRangeParams(sr_amplitude=a(sr_amplitude), r_eq=a(r_eq), sr_cut=a(sr_cut),
                            sr_cross=a(sr_cross))


def pair_weight(p: ShortRangeParams, c_i, c_j):
    """1 + χ (c_i − c_j)²: the factor of a pair's potential for fluid labels c (0 or 1)."""
    return 1.0 + p.sr_cross * (c_i - c_j) ** 2


class AbstractPairLaw(eqx.Module):
    """A pair law: its potential U(r) inside its cut-off, zero beyond (forces by ``jax.grad``).

    A new law is a subclass with ``cutoff`` and ``inside`` and one ``register_law`` line; every
    layer below (pair, all pairs, neighbour list), the schemes and ``--set short_range=NAME``
    then take it by name. ``cohesive`` says whether it has an attractive well (scenes held
    together by the pair force alone need one).
    """

    cohesive = True

    @abc.abstractmethod
    def cutoff(self, p: ShortRangeParams):
        """The cut-off radius r_c, Δ."""

    @abc.abstractmethod
    def inside(self, r, p: ShortRangeParams, rc, inside):
        """U(r) where ``inside`` (r < r_c); its value elsewhere is discarded (keep it finite)."""

    def potential(self, r, p: ShortRangeParams):
        """U(r) of one pair at distance ``r`` (scalar or array), zero beyond the cut-off."""
        rc = self.cutoff(p)
        inside = r < rc
        return jnp.where(inside, self.inside(r, p, rc, inside), 0.0)


class Paper(AbstractPairLaw):
    """Eq. 26: F = A sin(π r/r_eq) r̂, U = A (r_eq/π)(cos(π r/r_eq) − 1) for r < 2 r_eq."""

    def cutoff(self, p):
        return 2.0 * p.r_eq

    def inside(self, r, p, rc, inside):
        return p.sr_amplitude * (p.r_eq / math.pi) * (jnp.cos(math.pi * r / p.r_eq) - 1.0)  # eq. 26


class LennardJones(AbstractPairLaw):
    """Lennard-Jones with its minimum at r_eq, force-shifted to vanish at r_c = sr_cut r_eq."""

    def cutoff(self, p):
        return p.sr_cut * p.r_eq

    def inside(self, r, p, rc, inside):
        rs = jnp.where(inside, r, rc)  # keep the singular core out of masked lanes
        eps = well_depth(p)
        u_c = _lj(rc, p.r_eq)
        du_c = 12.0 * ((p.r_eq / rc) ** 6 - (p.r_eq / rc) ** 12) / rc  # dU_LJ/dr at r_c
        return eps * (_lj(rs, p.r_eq) - u_c - (rs - rc) * du_c)


class Polynomial(AbstractPairLaw):
    """U = ε' (a s⁴ − b s³), s = 1 − r/r_c, r_c = sr_cut r_eq: minimum exactly at r_eq."""

    def cutoff(self, p):
        return p.sr_cut * p.r_eq

    def inside(self, r, p, rc, inside):
        s = 1.0 - r / rc
        s_eq = 1.0 - 1.0 / p.sr_cut  # minimum at r = r_eq: 4a s³ − 3b s² = 0 there
        b_over_a = 4.0 * s_eq / 3.0
        depth_per_a = b_over_a * s_eq**3 / 4.0  # −U(s_eq)/a
        return well_depth(p) * (s**4 - b_over_a * s**3) / depth_per_a


class Soft(AbstractPairLaw):
    """Purely repulsive, U = ε (1 − r/r_eq)² for r < r_eq (DPD-like)."""

    cohesive = False

    def cutoff(self, p):
        return p.r_eq

    def inside(self, r, p, rc, inside):
        return well_depth(p) * (1.0 - r / rc) ** 2


class Cubic(AbstractPairLaw):
    """Purely repulsive, U = ε (1 − r/r_eq)³ for r < r_eq: ``"soft"`` with a stiffness U″ that
    goes to zero at the cut-off. ``"soft"``'s U″ jumps from 2ε/r_eq² to 0 there, so a pair at the
    cut-off answers a push and a pull differently and the particles' response is not linear in
    the displacement at any amplitude (``benchmarks/pair_law_linear.py``); this one's is."""

    cohesive = False

    def cutoff(self, p):
        return p.r_eq

    def inside(self, r, p, rc, inside):
        return well_depth(p) * (1.0 - r / rc) ** 3


PAIR_LAWS: dict[str, AbstractPairLaw] = {}


def register_law(name: str, law: AbstractPairLaw) -> AbstractPairLaw:
    """Make ``law`` reachable by ``name`` (``short_range=NAME``)."""
    PAIR_LAWS[name] = law
    return law


for _name, _law in (("paper", Paper()), ("lj", LennardJones()), ("poly", Polynomial()),
                    ("soft", Soft()), ("cubic", Cubic())):
    register_law(_name, _law)
LAWS = tuple(PAIR_LAWS)


def pair_law(law) -> AbstractPairLaw:
    """The law object of ``law`` (a registered name, or a law already)."""
    if isinstance(law, AbstractPairLaw):
        return law
    try:
        return PAIR_LAWS[law]
    except (KeyError, TypeError):
        raise ValueError(f"short_range must be 'none' or one of {', '.join(PAIR_LAWS)}; "
                         f"got {law!r}.") from None


def check_law(law: str) -> str:
    pair_law(law)
    return law


def cutoff(law, p: ShortRangeParams):
    """The law's cut-off radius r_c, Δ (2 r_eq for eq. 26, r_eq for ``"soft"``)."""
    return pair_law(law).cutoff(p)


def well_depth(p: ShortRangeParams):
    """ε = 2 A r_eq/π, eq. 26's well depth, shared by every law."""
    return 2.0 * p.sr_amplitude * p.r_eq / math.pi


def _lj(r, r_eq):
    s6 = (r_eq / r) ** 6
    return s6 * s6 - 2.0 * s6


def pair_potential(law, r, p: ShortRangeParams):
    """U(r) of one pair at distance ``r`` (scalar or array), zero beyond the cut-off."""
    return pair_law(law).potential(r, p)


def _safe_norm(dr):
    """|dr| with a finite gradient at dr = 0 (padding pairs of a neighbour list)."""
    r2 = jnp.sum(dr * dr, axis=-1)
    zero = r2 == 0
    return jnp.where(zero, 0.0, jnp.sqrt(jnp.where(zero, 1.0, r2)))


def pair_energy(law, dr: Float[Array, "2"], p: ShortRangeParams):
    """U(|dr|) for one displacement dr = x_i − x_j ``[2]``."""
    return pair_potential(law, _safe_norm(dr), p)


def pair_force(law, dr: Float[Array, "2"], p: ShortRangeParams):
    """F on i from j, −∂U/∂dr ``[2]`` (by ``jax.grad``); dr = x_i − x_j (minimum image)."""
    return -jax.grad(pair_energy, argnums=1)(law, dr, p)


DisplacementFn = Callable[[Array, Array], Array]


def brute_force_accelerations(law, p: ShortRangeParams, x: Float[Array, "n 2"],
                              displacement_fn: DisplacementFn, species=None) -> Float[Array, "n 2"]:
    """Σ_q F(x_p − x_q) over all pairs (eq. 3), the O(N²) reference: ``[n, 2]``.
    ``species``: fluid labels ``[n]`` (0 or 1) for a two-fluid law, or ``None``."""
    dr = jax.vmap(jax.vmap(displacement_fn, (None, 0)), (0, None))(x, x)  # [n, n, 2]
    f = jax.vmap(jax.vmap(lambda d: pair_force(law, d, p)))(dr)
    if species is not None:
        f = f * pair_weight(p, species[:, None], species[None, :])[..., None]
    self_pair = jnp.eye(x.shape[0], dtype=bool)[:, :, None]
    return jnp.sum(jnp.where(self_pair, 0.0, f), axis=1)


def brute_force_energy(law, p: ShortRangeParams, x: Float[Array, "n 2"],
                       displacement_fn: DisplacementFn, species=None):
    """Σ_{p<q} U_pq(|x_p − x_q|) over all pairs: the reference potential energy."""
    dr = jax.vmap(jax.vmap(displacement_fn, (None, 0)), (0, None))(x, x)
    u = pair_energy(law, dr, p)
    if species is not None:
        u = u * pair_weight(p, species[:, None], species[None, :])
    return 0.5 * jnp.sum(jnp.where(jnp.eye(x.shape[0], dtype=bool), 0.0, u))


def _pairs(idx: Int[Array, "..."], dense: bool, n: int):
    """(i, j, valid) flat arrays of a neighbour list's pairs (padding has index n)."""
    if dense:
        i = jnp.broadcast_to(jnp.arange(n, dtype=idx.dtype)[:, None], idx.shape).reshape(-1)
        j = idx.reshape(-1)
    else:  # jax-md's sparse lists are [2, capacity]: (receiver, sender)
        i, j = idx[0], idx[1]
    return i, j, j < n


def neighbor_accelerations(law, p: ShortRangeParams, x: Float[Array, "n 2"], idx,
                           displacement_fn: DisplacementFn, *, dense: bool,
                           ordered: bool = False, species=None) -> Float[Array, "n 2"]:
    """Σ_q F(x_p − x_q) over a neighbour list's pairs: ``[n, 2]``.

    Args:
        idx: jax-md ``NeighborList.idx``: ``[n, capacity]`` (Dense) or ``[2, capacity]``
            (Sparse / OrderedSparse; padding entries are n).
        dense: the list is Dense.
        ordered: the list is OrderedSparse (each pair once; its force is added to both ends with
            opposite signs, Newton's third law by construction).
        species: fluid labels ``[n]`` (0 or 1) for a two-fluid law, or ``None``.
    """
    n = x.shape[0]
    i, j, valid = _pairs(idx, dense, n)
    jj = jnp.where(valid, j, 0)
    dr = jax.vmap(displacement_fn)(x[i], x[jj])
    f = jnp.where(valid[:, None], jax.vmap(lambda d: pair_force(law, d, p))(dr), 0.0)
    if species is not None:
        f = f * pair_weight(p, species[i], species[jj])[:, None]
    if dense:
        return f.reshape(n, -1, 2).sum(axis=1)
    out = jax.ops.segment_sum(f, jnp.where(valid, i, n), num_segments=n + 1)[:n]
    if ordered:
        out = out - jax.ops.segment_sum(f, jnp.where(valid, j, n), num_segments=n + 1)[:n]
    return out


def neighbor_energy(law, p: ShortRangeParams, x: Float[Array, "n 2"], idx,
                    displacement_fn: DisplacementFn, *, dense: bool, ordered: bool = False,
                    species=None):
    """Σ_{pairs} U_pq over a neighbour list (each pair once); ``species`` as above."""
    n = x.shape[0]
    i, j, valid = _pairs(idx, dense, n)
    jj = jnp.where(valid, j, 0)
    dr = jax.vmap(displacement_fn)(x[i], x[jj])
    u = jnp.where(valid, pair_energy(law, dr, p), 0.0)
    if species is not None:
        u = u * pair_weight(p, species[i], species[jj])
    return jnp.sum(u) if ordered else 0.5 * jnp.sum(u)


def pair_virial(law, r, p: ShortRangeParams):
    """r F(r) = −r U'(r) of one pair (positive when repulsive), for the virial pressure."""
    return -r * jax.vmap(jax.grad(lambda s: pair_potential(law, s, p)))(jnp.ravel(r)).reshape(jnp.shape(r))


def equilibrium_distance(law, p: ShortRangeParams) -> float:
    """The pair distance where F = 0 inside the cut-off (r_eq, or just below it for "lj")."""
    from scipy.optimize import brentq

    force = jax.jit(jax.grad(lambda s: pair_potential(law, s, p)))
    f = lambda r: float(force(jnp.asarray(r, p.r_eq.dtype)))  # noqa: E731
    r_eq = float(p.r_eq)
    hi = 1.5 * r_eq if isinstance(pair_law(law), Paper) else 0.9999 * float(cutoff(law, p))
    return brentq(f, 0.8 * r_eq, hi, xtol=1e-14)
