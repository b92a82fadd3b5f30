"""Test support: units whose every part error is drawn i.i.d. normal (not a tolerance preset)."""

import numpy as np

from rvfault.dynamics.defects.unit_errors import UnitErrors

#: Part errors in metres (lobe_pitch, in radians, is scaled by a 60 mm lever).
LENGTH_FIELDS = ("pin_radial", "pin_tangential", "pin_radius", "lobe_profile", "disc_runout",
                 "eccentric_runout", "carrier_hole", "main_bearing_runout", "sun_runout",
                 "planet_runout")


def random_unit(geometry, seed: int, scale: float) -> UnitErrors:
    """Every part error N(0, scale) [m]; the lobe pitch N(0, scale / 60 mm) [rad]."""
    zero = UnitErrors.zero_for(geometry)
    rng = np.random.default_rng(seed)
    f = {name: rng.normal(0, scale, getattr(zero, name).shape) for name in LENGTH_FIELDS}
    f["lobe_pitch"] = rng.normal(0, scale / 60e-3, zero.lobe_pitch.shape)
    return zero.replace(**f)
