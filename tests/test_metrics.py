"""Metrics against hand-computed values (spec 01 eqs 73-74, spec 02 §10) and input validation."""
import numpy as np
import pytest

from parallel_dyn import InputError, metrics as M

A, W = 0.3, 5.0
T_PERIOD = 2 * np.pi / W


def _sine_samples(n=20001, periods=1):
    t = np.linspace(0, periods * T_PERIOD, n)
    return t, A * np.sin(W * t)


def test_rms_of_a_sinusoid_is_amplitude_over_sqrt2():
    t = np.arange(1000) * T_PERIOD / 1000  # whole period, endpoint excluded: exact for the sample mean
    e = A * np.sin(W * t)
    assert M.rms(e) == pytest.approx(A / np.sqrt(2), rel=1e-12)
    t2, e2 = _sine_samples()
    assert M.rms(e2, t=t2) == pytest.approx(A / np.sqrt(2), rel=1e-8)  # time-weighted (trapezoidal)
    two = np.column_stack([e, 2 * np.ones_like(e)])
    np.testing.assert_allclose(M.rms(two), [A / np.sqrt(2), 2.0], rtol=1e-12)
    assert isinstance(M.rms(e), float)


def test_rmsj_in_degrees_and_radians():
    e = np.column_stack([np.full(10, 0.01), np.full(10, -0.02), np.zeros(10), np.full(10, 0.02)])  # rad
    expected_rad = np.sqrt(0.01 ** 2 + 0.02 ** 2 + 0.02 ** 2)  # = 0.03
    assert M.rmsj(e, unit="rad") == pytest.approx(expected_rad, rel=1e-12)
    assert M.rmsj(e) == pytest.approx(np.degrees(expected_rad), rel=1e-12)  # default deg
    assert M.rmsj(e[:, 0], unit="rad") == pytest.approx(0.01)


def test_rmsc_units_and_translation_only():
    # constant errors: x 1 mm, y -2 mm, z 2 mm, s 0.01 rad
    e = np.tile([1e-3, -2e-3, 2e-3, 0.01], (7, 1))
    assert M.rmsc_translation(e) == pytest.approx(3.0, rel=1e-12)  # mm
    assert M.rmsc_translation(e, length_unit="m") == pytest.approx(3e-3, rel=1e-12)
    assert M.rmsc(e, s_unit="rad") == pytest.approx(np.sqrt(9 + 0.01 ** 2), rel=1e-12)
    assert M.rmsc(e) == pytest.approx(np.sqrt(9 + np.degrees(0.01) ** 2), rel=1e-12)  # s in deg
    assert M.rmsc_translation(e[:, :3]) == pytest.approx(3.0)
    # sign-blind: desired - actual or actual - desired give the same value
    assert M.rmsc(-e) == M.rmsc(e)


def test_iae_of_a_sinusoid():
    t, e = _sine_samples()
    res = M.iae(t, e)  # integral of |A sin wt| over one period = 4 A / w
    assert res.per_component[0] == pytest.approx(4 * A / W, rel=1e-7)
    assert res.sum == res.norm == pytest.approx(4 * A / W, rel=1e-7)


def test_iae_aggregations():
    t = np.linspace(0.0, 2.0, 5)
    e = np.tile([3.0, -4.0], (5, 1))  # constant error vector of length 5
    res = M.iae(t, e)
    np.testing.assert_allclose(res.per_component, [6.0, 8.0])
    assert res.sum == pytest.approx(14.0) and res.norm == pytest.approx(10.0)
    # non-uniform sampling: a ramp e = t on [0, 1] has IAE 1/2 exactly with the trapezoidal rule
    tr = np.array([0.0, 0.1, 0.15, 0.6, 1.0])
    assert M.iae(tr, tr).sum == pytest.approx(0.5, rel=1e-14)


def test_max_abs():
    e = np.array([[0.1, -0.5], [-0.3, 0.2]])
    np.testing.assert_array_equal(M.max_abs(e), [0.3, 0.5])
    assert M.max_abs([1.0, -2.0]) == 2.0


def test_control_effort():
    t, tau = _sine_samples()
    ce = M.control_effort(t, np.column_stack([tau, np.full_like(tau, 2.0)]))
    # integral of A^2 sin^2 over a period = A^2 T / 2; of 2^2 over T = 4 T
    np.testing.assert_allclose(ce.integral_sq, [A ** 2 * T_PERIOD / 2, 4 * T_PERIOD], rtol=1e-8)
    np.testing.assert_allclose(ce.rms, [A / np.sqrt(2), 2.0], rtol=1e-8)
    assert ce.total == pytest.approx(A ** 2 * T_PERIOD / 2 + 4 * T_PERIOD, rel=1e-8)
    assert ce.rms_total == pytest.approx(np.sqrt(A ** 2 / 2 + 4), rel=1e-8)
    assert ce.duration == pytest.approx(T_PERIOD)


@pytest.mark.parametrize("call", [
    lambda: M.rms([]),
    lambda: M.rms(np.zeros((2, 2, 2))),
    lambda: M.rms([0.0, np.nan]),
    lambda: M.rms([0.0, 1.0], t=[0.0]),
    lambda: M.rmsj(np.zeros((3, 4)), unit="grad"),
    lambda: M.rmsc(np.zeros((3, 3))),
    lambda: M.rmsc(np.zeros((3, 4)), s_unit="mm"),
    lambda: M.rmsc(np.zeros(4)),
    lambda: M.rmsc_translation(np.zeros((3, 2))),
    lambda: M.iae([0.0, 1.0, 2.0], np.zeros(2)),  # one instant per sample
    lambda: M.iae([0.0, 1.0, 1.0], np.zeros(3)),  # not strictly increasing
    lambda: M.iae([0.0], np.zeros(1)),  # cannot integrate one sample
    lambda: M.iae([0.0, np.inf], np.zeros(2)),
    lambda: M.control_effort([0.0, 1.0], np.zeros((3, 2))),
    lambda: M.max_abs(np.zeros((0, 3))),
])
def test_bad_input_raises_input_error(call):
    with pytest.raises(InputError):
        call()


def test_integer_instants_do_not_wrap_around():
    """Timestamps as small integers (a tick counter): -100 to 100 is 200 ticks, not an int8 wrap-around."""
    t = np.array([-100, 0, 100], dtype=np.int8)
    ce = M.control_effort(t, [1.0, 1.0, 1.0])
    assert ce.duration == 200.0 and ce.total == pytest.approx(200.0)
    assert M.iae(t, [2.0, 2.0, 2.0]).sum == pytest.approx(400.0)
    assert M.rms([1.0, 3.0, 3.0], t=t) == pytest.approx(np.sqrt((100 * (1 + 9) / 2 + 100 * 9) / 200))
