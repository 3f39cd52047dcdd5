"""Rules of the verifier's assembly (verify/verifier.py) found unstated by the mutation
campaign (issue 17)."""

from __future__ import annotations

import pytest

from ssmcheck.iso15066.ssm import SsmParameters
from ssmcheck.verify.verifier import reach_parameters


@pytest.mark.parametrize(
    ("mode", "v_h_constant", "v_h_max", "expected"),
    [
        ("measured", 1.6, 2.0, 2.0),  # reach region: the person may come at v_h_max
        ("measured", 1.6, 0.5, 0.5),  # measured mode: v_h_constant plays no part
        ("constant", 1.6, 2.0, 2.0),  # the larger of the two
        ("constant", 1.6, 1.0, 1.6),
        ("constant", 1.6, 0.0, 1.6),  # v_h_max = 0 never lowers the constant
    ],
)
def test_reach_regions_are_checked_at_the_larger_speed(mode, v_h_constant, v_h_max, expected):
    """Pairs with a reach region use ``v_h_mode = "constant"`` at ``max(v_h_max,
    v_h_constant if constant mode else 0)``; every other constant is unchanged."""
    params = SsmParameters(v_h_mode=mode, v_h_constant=v_h_constant, a_max=2.5, tol_v=2e-3)
    reach = reach_parameters(params, v_h_max)
    assert (reach.v_h_mode, reach.v_h_constant) == ("constant", expected)
    assert (reach.a_max, reach.T_r, reach.static_margin, reach.tol_v) == (
        2.5,
        params.T_r,
        params.static_margin,
        2e-3,
    )


def test_a_person_who_cannot_move_keeps_the_measured_mode():
    """``v_h_max = 0`` in measured mode: nobody can move in a gap, the region's zero velocity
    gives ``v_h = 0``; the parameters are returned unchanged (no constant mode at 0 m/s,
    which SsmParameters would refuse)."""
    params = SsmParameters()
    assert reach_parameters(params, 0.0) is params
