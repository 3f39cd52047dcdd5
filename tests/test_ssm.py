"""Tests of ssmcheck.iso15066.ssm: eq. (6), its forward form, speeds and parameters."""

from __future__ import annotations

import dataclasses
import math
from decimal import Decimal, getcontext

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from numpy.testing import assert_allclose, assert_array_equal

from ssmcheck.errors import InputError
from ssmcheck.iso15066 import (
    SsmParameters,
    human_approach_speed,
    is_compliant,
    max_approach_speed,
    required_separation,
    robot_approach_speed,
)

DEFAULT = SsmParameters()  # a = 3, T_r = 0.15, C + Z_d + Z_r = 0.05 + 0.05 + 0.02 = 0.12
EPS = np.finfo(float).eps


def _textbook_v_max_decimal(d: str, v_h: str, a: str, t_r: str, margin: str) -> float:
    """Eq. (6) in its textbook form, evaluated with 60-digit decimals (reference, not our code)."""
    getcontext().prec = 60
    dd, vh, aa, tr = Decimal(d), Decimal(v_h), Decimal(a), Decimal(t_r)
    k = Decimal(margin) - dd
    rad = vh * vh + (aa * tr) ** 2 - 2 * aa * k
    if rad < 0:
        return 0.0
    return max(float(rad.sqrt() - aa * tr - vh), 0.0)


# ------------------------------------------------------------------------- hand-derived values


def test_v_max_hand_computed_static_human() -> None:
    """a=3, T_r=0.15, C+Zd+Zr=0.12, v_h=0, d=0.3.

    K = 0.12 - 0.3 = -0.18; radicand = 0^2 + (3*0.15)^2 - 2*3*(-0.18) = 0.2025 + 1.08 = 1.2825;
    v_max = sqrt(1.2825) - 0.45 - 0 = 0.68247516...
    """
    assert max_approach_speed(0.3, 0.0, DEFAULT) == pytest.approx(
        math.sqrt(1.2825) - 0.45, rel=1e-14
    )


def test_v_max_hand_computed_moving_human() -> None:
    """v_h=0.5, d=0.5: K = -0.38; radicand = 0.25 + 0.2025 + 2.28 = 2.7325; v_max = sqrt - 0.95."""
    assert max_approach_speed(0.5, 0.5, DEFAULT) == pytest.approx(
        math.sqrt(2.7325) - 0.95, rel=1e-14
    )


def test_v_max_hand_computed_exact_root() -> None:
    """d = 0.345 + 1/3, v_h = 0.5 gives v_max = 1 exactly (a perfect-square radicand).

    K = 0.12 - 0.345 - 1/3 = -0.225 - 1/3; -2aK = 6 (0.225 + 1/3) = 1.35 + 2 = 3.35;
    radicand = 0.25 + 0.2025 + 3.35 = 3.8025 = 1.95^2; v_max = 1.95 - 0.45 - 0.5 = 1.
    """
    assert max_approach_speed(0.345 + 1.0 / 3.0, 0.5, DEFAULT) == pytest.approx(1.0, rel=1e-14)


def test_required_separation_hand_computed() -> None:
    """v_rh = 1, v_h = 0.5: d = 0.5 (0.15 + 1/3) + 1*0.15 + 1/6 + 0.12 = 0.345 + 1/3.

    0.5*0.15 = 0.075 and 0.5/3 = 1/6; 0.075 + 0.15 + 0.12 = 0.345; 1/6 + 1/6 = 1/3.
    This is the forward form of the previous test (the same point on the curve).
    """
    assert required_separation(1.0, 0.5, DEFAULT) == pytest.approx(0.345 + 1.0 / 3.0, rel=1e-15)


def test_required_separation_at_rest_is_static_margin_plus_human_travel() -> None:
    """v_rh = 0: d = v_h T_r + C + Z_d + Z_r = 1.6 * 0.15 + 0.12 = 0.36."""
    assert required_separation(0.0, 1.6, DEFAULT) == pytest.approx(0.36, rel=1e-15)


def test_constant_human_speed_value() -> None:
    """ISO 13855 v_h = 1.6, d = 1: K = -0.88; radicand 2.56 + 0.2025 + 5.28 = 8.0425;
    v_max = sqrt(8.0425) - 0.45 - 1.6."""
    params = SsmParameters(v_h_mode="constant")
    v_h = human_approach_speed([1.0, 0.0, 0.0], [5.0, 0.0, 0.0], params)  # receding, ignored
    assert v_h == 1.6
    assert max_approach_speed(1.0, v_h, params) == pytest.approx(
        math.sqrt(8.0425) - 2.05, rel=1e-14
    )


# ------------------------------------------------------------------------------------ clamping


def test_clamped_to_zero_below_threshold() -> None:
    """d below C + Z_d + Z_r + v_h T_r gives 0, both with a negative radicand and a negative root.

    d = 0, v_h = 0: radicand 0.2025 - 2*3*0.12 = 0.2025 - 0.72 < 0 -> 0.
    d = 0.1, v_h = 0: radicand 0.2025 - 6*0.02 = 0.0825 >= 0, sqrt = 0.287 < 0.45 -> 0.
    d = 0.15, v_h = 1: threshold 0.12 + 0.15 = 0.27 > 0.15 -> 0.
    """
    out = max_approach_speed([0.0, 0.1, 0.15], [0.0, 0.0, 1.0], DEFAULT)
    assert_array_equal(out, [0.0, 0.0, 0.0])


def test_exactly_at_threshold_is_zero() -> None:
    """With binary-exact parameters the threshold d = C + Z_d + Z_r + v_h T_r gives exactly 0.

    C = 1/16, Z_d = Z_r = 1/32 (margin 1/8), T_r = 1/8, a = 2, v_h = 1: threshold 1/4 exactly.
    Just above it (1/4 + 2^-20) the bound is positive. With the decimal defaults the threshold
    0.12 + 0.5*0.15 is not exactly representable, so the result is 0 up to rounding.
    """
    p = SsmParameters(a_max=2.0, T_r=0.125, C=0.0625, Z_d=0.03125, Z_r=0.03125)
    assert max_approach_speed(0.25, 1.0, p) == 0.0
    assert max_approach_speed(0.25 + 2.0**-20, 1.0, p) > 0.0
    v = max_approach_speed(DEFAULT.static_margin + 0.5 * DEFAULT.T_r, 0.5, DEFAULT)
    assert 0.0 <= v <= 1e-14


def test_receding_human_speed_is_not_credited() -> None:
    """A negative v_h is treated as 0 in both directions (never credits a receding human)."""
    assert max_approach_speed(0.4, -2.0, DEFAULT) == max_approach_speed(0.4, 0.0, DEFAULT)
    assert required_separation(0.7, -2.0, DEFAULT) == required_separation(0.7, 0.0, DEFAULT)


def test_receding_robot_required_separation_is_the_v0_threshold() -> None:
    """required_separation evaluates v_rh < 0 as 0: C + Z_d + Z_r + v_h T_r = 0.12 + 0.15."""
    assert required_separation(-1.0, 1.0, DEFAULT) == pytest.approx(0.27, rel=1e-15)


# ------------------------------------------------------------------------ numerical robustness


def test_small_deceleration_keeps_full_precision() -> None:
    """a = 1e-9, v_h = 1, d = 1.27 (margin beyond threshold 1 m): matches 60-digit decimals.

    The textbook form sqrt(1 + ~2e-9) - 1 - 1.5e-10 loses ~7 digits in double precision here;
    the implementation must agree with the high-precision reference to 1e-13 relative.
    """
    p = SsmParameters(a_max=1e-9)
    ref = _textbook_v_max_decimal("1.27", "1", "1e-9", "0.15", "0.12")
    assert ref == pytest.approx(1e-9, rel=1e-8)
    assert max_approach_speed(1.27, 1.0, p) == pytest.approx(ref, rel=1e-13)


def test_fast_human_small_margin_keeps_precision() -> None:
    """v_h = 1000 m/s, margin 1e-3 m beyond the threshold: agrees with 60-digit decimals."""
    d = 0.12 + 1000 * 0.15 + 1e-3
    ref = _textbook_v_max_decimal(repr(d), "1000", "3", "0.15", "0.12")
    assert max_approach_speed(d, 1000.0, DEFAULT) == pytest.approx(ref, rel=1e-9)


def test_huge_and_infinite_separation() -> None:
    """d = 1e308 stays finite (the radicand 6e308 would overflow); d = inf gives inf.

    For d = 1e308, v_max = sqrt(6 (1e308 - 0.12) + 0.2025) - 0.45 ~= sqrt(6) * 1e154.
    """
    v = max_approach_speed(np.array([1e308, np.inf, 1e6]), 0.0, DEFAULT)
    assert v[0] == pytest.approx(math.sqrt(6.0) * 1e154, rel=1e-14)
    assert v[1] == math.inf
    assert v[2] == pytest.approx(math.sqrt(0.2025 + 6.0 * (1e6 - 0.12)) - 0.45, rel=1e-14)


def test_zero_reaction_time_and_static_human() -> None:
    """T_r = 0, v_h = 0: v_max = sqrt(2 a (d - margin)); at d = margin exactly 0 (no 0/0)."""
    p = SsmParameters(T_r=0.0)
    out = max_approach_speed([p.static_margin, p.static_margin + 1.5], 0.0, p)
    assert out[0] == 0.0
    assert out[1] == pytest.approx(3.0, rel=1e-14)  # sqrt(2 * 3 * 1.5) = 3


def test_nan_propagates_and_is_non_compliant() -> None:
    """NaN separation or human speed gives NaN v_max, which is_compliant reports as False."""
    v = max_approach_speed([np.nan, 0.5], [0.0, np.nan], DEFAULT)
    assert np.isnan(v).all()
    assert not is_compliant(0.0, v, DEFAULT).any()


def test_scalar_in_scalar_out_and_broadcasting() -> None:
    """Scalars give numpy scalars; (3,1) separations against (4,) speeds give (3,4)."""
    assert np.ndim(max_approach_speed(0.3, 0.0, DEFAULT)) == 0
    out = max_approach_speed(np.linspace(0, 2, 3)[:, None], np.linspace(0, 1.5, 4), DEFAULT)
    assert out.shape == (3, 4)
    assert out[2, 0] == pytest.approx(math.sqrt(0.2025 + 6 * (2 - 0.12)) - 0.45, rel=1e-14)


# --------------------------------------------------------------------------------- properties

_params = st.builds(
    SsmParameters,
    a_max=st.floats(0.1, 10.0),
    T_r=st.floats(0.0, 0.5),
    C=st.floats(0.0, 0.2),
    Z_d=st.floats(0.0, 0.2),
    Z_r=st.floats(0.0, 0.2),
)
_dist = st.floats(0.0, 20.0)
_speed = st.floats(0.0, 3.0)
_PROPS = settings(max_examples=200, deadline=None)


@_PROPS
@given(_params, _dist, _dist, _speed)
def test_monotonic_non_decreasing_in_separation(
    p: SsmParameters, d1: float, d2: float, v_h: float
) -> None:
    """More separation never lowers v_max (up to 1e-15 relative rounding)."""
    lo, hi = sorted((d1, d2))
    v_lo, v_hi = max_approach_speed(lo, v_h, p), max_approach_speed(hi, v_h, p)
    assert v_lo <= v_hi * (1 + 1e-15) + 1e-300


@_PROPS
@given(_params, _dist, _speed, _speed)
def test_monotonic_non_increasing_in_human_speed(
    p: SsmParameters, d: float, vh1: float, vh2: float
) -> None:
    """A faster human never raises v_max (up to 1e-15 relative rounding)."""
    lo, hi = sorted((vh1, vh2))
    assert max_approach_speed(d, hi, p) <= max_approach_speed(d, lo, p) * (1 + 1e-15) + 1e-300


@_PROPS
@given(_params, _dist, _speed)
def test_forward_form_inverts_v_max(p: SsmParameters, d: float, v_h: float) -> None:
    """required_separation(max_approach_speed(d, v_h), v_h) == d wherever v_max > 0."""
    v = max_approach_speed(d, v_h, p)
    assume(v > 0.0)
    assert required_separation(v, v_h, p) == pytest.approx(d, rel=1e-12, abs=1e-15)


@_PROPS
@given(_params, st.floats(1e-3, 5.0), _speed)
def test_v_max_inverts_forward_form(p: SsmParameters, v: float, v_h: float) -> None:
    """max_approach_speed(required_separation(v, v_h), v_h) == v for v > 0.

    Tolerance from the conditioning: d carries a rounding error of a few eps * d, and
    dv_max/dd = a / (a T_r + v_h + v_max), so |dv| <= 8 eps d a / (a T_r + v_h + v) + 4 eps v.
    """
    d = required_separation(v, v_h, p)
    tol = 8 * EPS * d * p.a_max / (p.a_max * p.T_r + v_h + v) + 4 * EPS * v
    assert abs(max_approach_speed(d, v_h, p) - v) <= tol


@_PROPS
@given(_params, _dist, _speed)
def test_stopping_is_always_compliant(p: SsmParameters, d: float, v_h: float) -> None:
    """v_max >= 0 everywhere, so u = 0 (v_rh = 0) passes is_compliant at any separation."""
    v_max = max_approach_speed(d, v_h, p)
    assert v_max >= 0.0
    assert is_compliant(0.0, v_max, p)


# ---------------------------------------------------------------------- approach speeds, check


def test_human_approach_speed_measured() -> None:
    """n_rh = +x (robot -> human). Human moving -x at 0.5 approaches: v_h = -n.c' = 0.5.

    Moving +x (receding) gives -0.5, clamped to 0; sideways motion (+y) contributes nothing.
    """
    n = np.array([[1.0, 0, 0], [1.0, 0, 0], [1.0, 0, 0]])
    c_dot = np.array([[-0.5, 0.2, 0], [0.5, 0, 0], [0, 3.0, 0]])
    assert_allclose(human_approach_speed(n, c_dot, DEFAULT), [0.5, 0.0, 0.0], atol=0)


def test_human_approach_speed_constant_mode_broadcasts() -> None:
    """Constant mode returns v_h_constant on the broadcast shape of the inputs, (5,1,3)x(4,3)."""
    p = SsmParameters(v_h_mode="constant", v_h_constant=2.0)
    out = human_approach_speed(np.ones((5, 1, 3)), np.zeros((4, 3)), p)
    assert out.shape == (5, 4)
    assert (out == 2.0).all()


def test_human_approach_speed_nan_stays_nan() -> None:
    """A NaN (unknown) human velocity gives NaN v_h in measured mode, not 0 (not credited)."""
    assert np.isnan(human_approach_speed([1.0, 0, 0], [np.nan, 0, 0], DEFAULT))


def test_robot_approach_speed() -> None:
    """n = (0, 0.6, 0.8): v = (1,1,1) gives 0.6 + 0.8 = 1.4; v = (0,-1,0) gives -0.6 (receding)."""
    out = robot_approach_speed([0.0, 0.6, 0.8], np.array([[1.0, 1, 1], [0, -1, 0]]))
    assert_allclose(out, [1.4, -0.6], rtol=1e-15)


def test_approach_speed_shape_error_names_field() -> None:
    """Vectors without 3 components raise InputError naming the argument."""
    with pytest.raises(InputError, match=r"robot_point_velocity: expected vectors of shape"):
        robot_approach_speed([1.0, 0, 0], [1.0, 2.0])
    with pytest.raises(InputError, match=r"normal_rh: expected vectors of shape"):
        human_approach_speed(1.0, [1.0, 0, 0], DEFAULT)


def test_is_compliant_is_inclusive() -> None:
    """v_rh <= v_max + tol_v with equality allowed (binary-exact: 0.5 + 0.25 = 0.75).

    Just above (0.75 + 2^-50) fails; receding robots pass at v_max = 0; NaN fails.
    """
    p = SsmParameters(tol_v=0.25)
    out = is_compliant([0.75, 0.75 + 2.0**-50, -1.0, np.nan], [0.5, 0.5, 0.0, 0.5], p)
    assert_array_equal(out, [True, False, True, False])
    assert is_compliant(0.5009, 0.5, DEFAULT)  # default tol_v = 1e-3
    assert not is_compliant(0.5011, 0.5, DEFAULT)


# ---------------------------------------------------------------------------------- parameters


def test_defaults_and_static_margin() -> None:
    """Defaults as docs/design.md#ssm; static margin C + Z_d + Z_r = 0.05 + 0.05 + 0.02 = 0.12."""
    p = SsmParameters()
    assert (p.a_max, p.T_r, p.C, p.Z_d, p.Z_r) == (3.0, 0.15, 0.05, 0.05, 0.02)
    assert (p.v_h_mode, p.v_h_constant, p.tol_v) == ("measured", 1.6, 1e-3)
    assert p.static_margin == pytest.approx(0.12, rel=1e-15)


def test_parameters_are_frozen_and_normalised_to_float() -> None:
    """SsmParameters is immutable; integers are stored as floats."""
    p = SsmParameters(a_max=2)
    assert isinstance(p.a_max, float) and p.a_max == 2.0
    with pytest.raises(dataclasses.FrozenInstanceError):
        p.a_max = 5.0  # type: ignore[misc]


@pytest.mark.parametrize(
    ("field", "value", "message"),
    [
        ("a_max", 0.0, "must be > 0"),
        ("a_max", -1.0, "must be > 0"),
        ("a_max", math.nan, "must be finite"),
        ("T_r", -0.01, "must be >= 0"),
        ("T_r", math.inf, "must be finite"),
        ("C", -0.1, "must be >= 0"),
        ("Z_d", -0.1, "must be >= 0"),
        ("Z_r", -0.1, "must be >= 0"),
        ("tol_v", -1e-3, "must be >= 0"),
        ("v_h_constant", 0.0, "must be > 0"),
        ("a_max", "3", "must be a number"),
        ("C", True, "must be a number"),
    ],
)
def test_parameter_validation_names_the_field(field: str, value: object, message: str) -> None:
    """Each invalid value raises InputError whose one-line message starts with the field name."""
    with pytest.raises(InputError) as info:
        SsmParameters(**{field: value})
    text = str(info.value)
    assert text.startswith(f"{field}: {message}"), text
    assert info.value.field == field
    assert "\n" not in text


def test_unknown_mode_lists_alternatives() -> None:
    """An unknown v_h_mode names the field and lists the valid modes."""
    with pytest.raises(InputError, match=r"^v_h_mode: unknown .*'measured', 'constant'"):
        SsmParameters(v_h_mode="iso13855")  # type: ignore[arg-type]
