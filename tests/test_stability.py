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
