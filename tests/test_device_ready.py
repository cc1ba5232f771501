"""Nothing in the scanned step calls back to the host (issue 21, item 5): a step that ran on an
accelerator would otherwise stall on a host round trip every step. The one callback allowed is
equinox's ``error_if`` (the pair law's cut-off against the list's), which sits in the error
branch of a ``cond`` and runs only when that error is raised."""

import pytest

CALLBACKS = ("pure_callback", "io_callback", "debug_callback", "callback")


def _callbacks(jaxpr, in_cond=False, found=None):
    """``[(primitive, inside a cond branch)]`` of every host callback in ``jaxpr``, recursively."""
    found = [] if found is None else found
    for eqn in jaxpr.eqns:
        name = eqn.primitive.name
        if name in CALLBACKS:
            found.append((name, in_cond))
        for value in eqn.params.values():
            for sub in value if isinstance(value, (list, tuple)) else (value,):
                inner = getattr(sub, "jaxpr", sub)
                if hasattr(inner, "eqns"):
                    _callbacks(inner, in_cond or name == "cond", found)
    return found


@pytest.mark.parametrize("knobs", [{}, {"short_range": "soft", "sr_coupling": "direct", "sr_start": "balanced"},
                                   {"scheme": "incompressible", "dt": 0.5},
                                   {"scheme": "incompressible", "dt": 0.5, "short_range": "soft"}],
                         ids=["adiabatic", "adiabatic-pairs", "theta", "theta-pairs"])
def test_the_scanned_step_makes_no_host_callback(knobs):
    import warnings

    import jax

    import jaxpic
    from jaxpic.scenes import rayleigh_taylor

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the 16² scene's limit warnings are not the point here
        scene = rayleigh_taylor(nx=16, ny=16, y_int=8.0, y_size=2.0, rho1=2.0, rho2=6.0, pm_top=6.0,
                                **knobs)
    run = jaxpic.trajectory(scene.scheme.step, 2, save_every=1)
    found = _callbacks(jax.make_jaxpr(run)(scene.state, scene.params).jaxpr)
    assert all(in_cond for _, in_cond in found), found
    if knobs.get("short_range"):  # the walk sees the error branch's callback: it can fail
        assert found
