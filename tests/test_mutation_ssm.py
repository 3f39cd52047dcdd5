"""Rules of eq. (6) and its helpers that the mutation campaign found unstated (issue 17).

Hand numbers use the default cell: a = 3 m/s^2, T_r = 0.15 s, C + Z_d + Z_r = 0.12 m.
"""

from __future__ import annotations

import numpy as np

from ssmcheck.iso15066.ssm import (
    SsmParameters,
    human_approach_speed,
    is_compliant,
    max_approach_speed,
    required_separation,
    robot_approach_speed,
)

DEFAULT = SsmParameters()


def test_scalar_inputs_give_numpy_scalars_not_0d_arrays():
    """Every public function returns a numpy scalar (``np.floating`` / ``np.bool_``, as a ufunc
    does) for scalar inputs, and an array of the input's shape otherwise, also for shape
    (1,)."""
    n, v = np.array([0.0, 1.0, 0.0]), np.array([0.0, -0.5, 0.0])
    scalars = [
        max_approach_speed(0.5, 0.2, DEFAULT),
        required_separation(0.5, 0.2, DEFAULT),
        human_approach_speed(n, v, DEFAULT),
        robot_approach_speed(n, v),
        human_approach_speed(n, v, SsmParameters(v_h_mode="constant")),
    ]
    for x in scalars:
        assert isinstance(x, np.floating) and not isinstance(x, np.ndarray)
    assert isinstance(is_compliant(0.1, 0.2, DEFAULT), np.bool_)
    assert max_approach_speed([0.5], [0.2], DEFAULT).shape == (1,)
    assert human_approach_speed(n[None], v[None], DEFAULT).shape == (1,)
