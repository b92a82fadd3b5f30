"""UnitErrors: shapes validated per field, JSON round trip, sizes from a geometry."""

import json

import numpy as np
import pytest

from rvfault.dynamics.parts.parameters import Geometry
from rvfault.dynamics.defects.unit_errors import FIELD_UNITS, UnitErrors
from rvfault.errors import ParameterError


def _random_unit(rng, z_p=40, z_g=39, n_cranks=3, n_discs=2):
    zero = UnitErrors.zero(z_p, z_g, n_cranks, n_discs)
    return zero.replace(**{k: rng.normal(0.0, 1e-6, getattr(zero, k).shape) for k in FIELD_UNITS})


def test_zero_shapes_match_the_documented_table():
    u = UnitErrors.zero(40, 39, n_cranks=3, n_discs=2)
    assert u.pin_radial.shape == u.pin_tangential.shape == u.pin_radius.shape == (40,)
    assert u.lobe_profile.shape == u.lobe_pitch.shape == (2, 39)
    assert u.disc_runout.shape == (2, 2)
    assert u.eccentric_runout.shape == (3, 2, 2)
    assert u.carrier_hole.shape == (3, 2) and u.planet_runout.shape == (3, 2)
    assert u.main_bearing_runout.shape == u.sun_runout.shape == (2,)
    assert u.is_zero and (u.z_p, u.z_g, u.n_cranks, u.n_discs) == (40, 39, 3, 2)


@pytest.mark.parametrize("name", sorted(FIELD_UNITS))
def test_a_wrong_shape_names_the_field_and_the_expected_shape(name):
    u = UnitErrors.zero(40, 39)
    bad = np.zeros(getattr(u, name).shape + (1,))
    with pytest.raises(ParameterError) as info:
        u.replace(**{name: bad})
    # the size-defining fields are reported by the first field that disagrees with them
    assert info.value.what.startswith("unit_errors.")
    assert "shape" in info.value.problem


def test_a_wrong_length_reports_the_field_and_the_sizes():
    with pytest.raises(ParameterError) as info:
        UnitErrors.zero(40, 39).replace(lobe_pitch=np.zeros((2, 40)))
    assert info.value.what == "unit_errors.lobe_pitch"
    assert "(n_discs, z_g) = (2, 39)" in info.value.problem


def test_values_in_millimetres_and_non_finite_values_are_refused():
    u = UnitErrors.zero(40, 39)
    with pytest.raises(ParameterError, match="sun_runout"):
        u.replace(sun_runout=np.array([0.02, 0.0]))       # 20 mm: given in mm, not m
    with pytest.raises(ParameterError, match="pin_radius"):
        u.replace(pin_radius=np.full(40, np.nan))
    with pytest.raises(ParameterError, match="z_g = z_p - 1"):
        UnitErrors.zero(40, 38)


def test_arrays_are_read_only_copies():
    src = np.zeros(40)
    u = UnitErrors.zero(40, 39).replace(pin_radial=src)
    src[0] = 1e-6
    assert u.pin_radial[0] == 0.0
    with pytest.raises(ValueError):
        u.pin_radial[0] = 1.0


def test_json_round_trip_is_exact():
    u = _random_unit(np.random.default_rng(7))
    text = json.dumps(u.to_dict())
    back = UnitErrors.from_dict(json.loads(text))
    # repr of a float64 round-trips exactly through JSON, so equality is exact
    assert back == u
    assert back != u.scaled(2.0)


def test_from_dict_is_strict():
    d = UnitErrors.zero(40, 39).to_dict()
    with pytest.raises(ParameterError, match="unknown key"):
        UnitErrors.from_dict({**d, "pin_runout": [0.0, 0.0]})
    d.pop("sun_runout")
    with pytest.raises(ParameterError, match="sun_runout"):
        UnitErrors.from_dict(d)


def test_sizes_follow_the_geometry():
    g = Geometry()
    u = UnitErrors.zero_for(g)
    assert u.check_geometry(g) is u
    with pytest.raises(ParameterError, match="sized for"):
        UnitErrors.zero(30, 29).check_geometry(g)


def test_scaled_multiplies_every_field():
    u = _random_unit(np.random.default_rng(3))
    v = u.scaled(3.0)
    for name in FIELD_UNITS:
        np.testing.assert_array_equal(getattr(v, name), 3.0 * getattr(u, name))
