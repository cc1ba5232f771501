"""Time steps beyond the leapfrog limit are refused, and near it warned about, at build time."""

import pytest

from jaxpic.scenes import magnetosonic_wave, sound_wave


def test_courant_number_two_is_refused_naming_dt():
    with pytest.raises(ValueError, match=r"dt = 2\.5 gives a Courant number .* Use dt <= 2;"):
        sound_wave(nx=8, ny=4, ppc_side=1, dt=2.5)
    # the fast speed counts, not the sound speed: sqrt(1 + 3²) = 3.16, so dt = 0.7 is C = 2.2
    with pytest.raises(ValueError, match=r"c_max dt = 2\.21"):
        magnetosonic_wave(nx=8, ny=4, ppc_side=1, v_a=3.0, dt=0.7)


def test_courant_number_above_one_and_a_half_warns():
    with pytest.warns(UserWarning, match="Courant number 1.70"):
        sound_wave(nx=8, ny=4, ppc_side=1, dt=1.7)


def test_the_theta_schemes_growth_per_step():
    # The θ-scheme has no Courant limit; a dt over which the seeded mode grows by more than
    # e^GROWTH_STEP a step leaves no exponential phase (benchmarks/stability_map.py). On the small
    # RT scene just inside runs finite over the map's horizon (t = 100), just outside is refused.
    import numpy as np

    from jaxpic import simulate, theory
    from jaxpic.scenes import rayleigh_taylor
    from jaxpic.stability import GROWTH_STEP, LimitError

    small = dict(nx=16, ny=16, y_int=8.0, y_size=2.0, rho1=2.0, rho2=6.0, scheme="incompressible")
    gamma = theory.diffuse_incompressible(2 * np.pi / 16, 0.05, theory.TanhProfile(2.0, 6.0, 8.0, 2.0), 16)
    inside = rayleigh_taylor(**small, dt=0.99 * GROWTH_STEP / gamma)
    assert inside.theory["growth_rate"] == pytest.approx(gamma)
    assert inside.settings["growth_step"] < GROWTH_STEP == inside.settings["growth_limit"]
    d = simulate(inside, int(np.ceil(100 / inside.settings["dt"])), save_every=1, progress=False).diagnostics
    assert np.all(np.isfinite(d["kinetic_energy"]))
    with pytest.raises(LimitError, match=rf"gamma dt = .* > {GROWTH_STEP:g} with the theory's growth "
                                         rf"rate gamma = .*Use dt <= {GROWTH_STEP / gamma:.3g}"):
        rayleigh_taylor(**small, dt=1.01 * GROWTH_STEP / gamma)


def test_relaxation_that_damps_the_seeded_mode_warns():
    # eq. 6's relaxation damps a smooth flow at about nu (k^2/4)^n a step: on the paper's scene
    # nu = 0.5 of order 1 at dt = 0.1 was -13.8 % without a word (benchmarks/stability_map.py)
    import math
    import warnings

    from jaxpic.scenes import rayleigh_taylor
    from jaxpic.stability import RELAX_WARN, LimitWarning, check_relaxation

    k = 2 * math.pi / 64
    with pytest.warns(LimitWarning, match=r"nu = 0\.5 of order 1 at dt = 0\.1 damps the seeded mode .*"
                                          r"about 12% below theory .* nu_order >= 2"):
        assert check_relaxation(0.5, 1, k, 0.1, 0.0484) == pytest.approx(0.1245, abs=1e-3)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert check_relaxation(0.5, 3, k, 0.1, 0.0484) < RELAX_WARN  # the energy scheme's default
        assert check_relaxation(0.1, 1, k, 0.1, 0.0484) < RELAX_WARN
    with pytest.warns(LimitWarning, match="damps the seeded mode"):  # the scene makes the check
        rayleigh_taylor(nx=16, ny=16, y_int=8.0, y_size=2.0, rho1=2.0, rho2=6.0, pm_top=6.0, nu=0.5,
                        dt=0.1)


def test_a_seed_faster_than_sound_warns():
    # amplitude 5 on the paper's scene went non-finite at t = 110 (dt = 0.1) without a word
    import warnings

    from jaxpic.stability import SEED_MACH, LimitWarning, check_amplitude

    with pytest.warns(LimitWarning, match=r"amplitude = 5 seeds a flow faster than 1 c_s: .* Use "
                                          r"amplitude <= 1"):
        check_amplitude(5.0, "adiabatic")
    with pytest.warns(LimitWarning, match=r"amplitude = 1 seeds .* energy scheme .* -23\.6 %"):
        check_amplitude(1.0, "energy")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        for scheme, (most, _) in SEED_MACH.items():
            check_amplitude(most, scheme)


def test_the_energy_schemes_silent_misses_of_the_map_warn():
    # The map's energy-scheme points off theory with nothing said (y_size 0.5: -44 %; 32²: -8.5 %;
    # amplitude 0.01: -6.4 %) now warn, each naming its knob; the 64² default says nothing, and
    # the other schemes, within 2.2 % at the same points, are not warned.
    import warnings

    from jaxpic.scenes import rayleigh_taylor
    from jaxpic.stability import LimitWarning, check_energy_scene

    for args, knob in (((0.5, 64, 0.1), "y_size = 0.5"), ((4.0, 32, 0.1), "nx = 32"),
                       ((4.0, 64, 0.01), "amplitude = 0.01")):
        with pytest.warns(LimitWarning, match=knob):
            assert len(check_energy_scene("energy", *args)) == 1
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert check_energy_scene("energy", 4.0, 64, 0.1) == []
        assert check_energy_scene("adiabatic", 0.5, 32, 0.01) == []
    with pytest.warns(LimitWarning, match="forces='energy': nx = 16"):  # the scene makes the check
        rayleigh_taylor(forces="energy", nx=16, ny=16, y_int=8.0, y_size=2.0, rho1=2.0, rho2=6.0,
                        pm_top=6.0, dt=0.1)


def test_the_grid_coupled_pair_force_on_the_layered_scene_warns_far_inside_the_pair_limit():
    # The paper's scheme with the grid-coupled eq. 26 on RT 16² went non-finite at omega dt/n =
    # 0.68-0.93 without a word (benchmarks/stability_map.py; finite to t = 60 at 0.51, a run too
    # long for this suite). The map's own non-finite point warns when built; just inside the
    # threshold the check says nothing, and neither does a scheme and coupling not measured.
    import warnings

    from jaxpic.scenes import rayleigh_taylor
    from jaxpic.stability import LAYERED_PAIR_WARN, check_layered_pair_step

    most = LAYERED_PAIR_WARN["adiabatic", "grid"][0]
    with pytest.warns(UserWarning, match=rf"omega dt/n = 0\.68 > {most:g}: on the layered .* went "
                                         r"non-finite at omega dt/n = 0\.68"):
        scene = rayleigh_taylor(nx=16, ny=16, y_int=8.0, y_size=2.0, rho1=2.0, rho2=6.0, pm_top=6.0,
                                short_range="paper", sr_amplitude=3.0, dt=0.2)
    assert scene.settings["pair_step"] == pytest.approx(0.68, abs=0.005)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_layered_pair_step(0.98 * most, "adiabatic", "grid")
        check_layered_pair_step(2 * most, "adiabatic", "direct")


def test_a_mode_held_near_its_cut_off_by_csf_warns():
    # The map's sigma = 40 (gamma/gamma_0 = 0.47) had no exponential phase and 25-30 (0.71, 0.64)
    # were +6-7 % off, without a word; sigma = 20 (0.78) was +2.7 %. Below CUTOFF_WARN the
    # scene now warns, with the ratio; just above it, or without sigma, it says nothing.
    import warnings

    from jaxpic.scenes import rayleigh_taylor
    from jaxpic.stability import CUTOFF_WARN, LimitWarning, check_near_cutoff

    with pytest.warns(LimitWarning, match=r"sigma = 40 holds the seeded mode to 0\.47 .* no "
                                          r"exponential phase"):
        check_near_cutoff(40.0, 0.0227, 0.0484)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_near_cutoff(20.0, 1.01 * CUTOFF_WARN * 0.0484, 0.0484)
        check_near_cutoff(0.0, 0.01, 0.0484)
        rayleigh_taylor(nx=16, ny=16, y_int=8.0, y_size=2.0, rho1=2.0, rho2=6.0, pm_top=6.0,
                        sigma=0.5, dt=0.1)  # gamma/gamma_0 = 0.79
    with pytest.warns(LimitWarning, match=r"sigma = 1 holds the seeded mode to 0\.52"):
        rayleigh_taylor(nx=16, ny=16, y_int=8.0, y_size=2.0, rho1=2.0, rho2=6.0, pm_top=6.0,
                        sigma=1.0, dt=0.1)


def test_the_direct_pair_coupling_on_the_layered_scene_warns():
    # The direct coupling's particle-scale lattice instability (benchmarks/direct_swings.py) took
    # every direct-coupled RT run of the paper's scheme off its exponential phase without a word:
    # below nu = 0.05 it now warns; the grid coupling, nu = 0.05 and the schemes where it was
    # not seen (theta-scheme, 32²: -5.7 %) do not.
    import warnings

    from jaxpic.stability import DIRECT_LATTICE, LimitWarning, check_direct_lattice

    with pytest.warns(LimitWarning, match=r"sr_coupling='direct' under the adiabatic .* use "
                                          r"loader='hex' .* or nu >= 0\.05"):
        check_direct_lattice("adiabatic", "direct", 0.0)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_direct_lattice("adiabatic", "grid", 0.0)
        check_direct_lattice("adiabatic", "direct", DIRECT_LATTICE["adiabatic"][0])
        for scheme in ("incompressible", "energy"):
            check_direct_lattice(scheme, "direct", 0.0)
        check_direct_lattice("adiabatic", "direct", 0.0, "hex")  # the hexagonal start: not seen


def test_the_theta_schemes_short_modes_warn():
    # The theta-scheme's density smoothing took 15.8 % off m = 3 on 32 cells (10.7 cells a
    # wavelength) without a word; below THETA_MODE_WARN_CELLS it warns, the other schemes not.
    import warnings

    from jaxpic.stability import THETA_MODE_WARN_CELLS, LimitWarning, check_mode

    with pytest.warns(LimitWarning, match=r"wavelength of 10\.7 cells .* -15\.8 % at 10\.7"):
        check_mode(3, 32, "cic", scheme="incompressible")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_mode(3, 32, "cic", scheme="adiabatic")
        check_mode(1, int(THETA_MODE_WARN_CELLS), "cic", scheme="incompressible")
