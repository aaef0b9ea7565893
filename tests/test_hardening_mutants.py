"""Tests that kill the mutants `mutmut run` found surviving in the core modules (issue 11; the set and
the command are in pyproject.toml [tool.mutmut]). Each states a behaviour, checked against a hand value
or an exact message, that a plausible one-token bug changes."""
import re

import numpy as np
import pytest

from parallel_dyn import InputError, metrics as M

# --- metrics: time-weighted forms away from t = 0, integer samples, exact messages ----------------------------
T5 = np.array([5.0, 5.5, 7.0, 8.0])  # non-uniform, starting at 5 s: t_N - t_1 = 3 s, not t_N + t_1


def test_time_weighted_metrics_off_zero():
    e = np.array([1.0, 1.0, 3.0, 3.0])  # trapezoids: integral e^2 = 0.5 * 1 + 1.5 * 5 + 1 * 9 = 17
    assert M.rms(e, t=T5) == pytest.approx(np.sqrt(17 / 3), rel=1e-14)
    two = np.column_stack([e, -2 * e])
    np.testing.assert_allclose(M.rms(two, t=T5), [np.sqrt(17 / 3), 2 * np.sqrt(17 / 3)], rtol=1e-14)
    assert M.rmsj(two, unit="rad", t=T5) == pytest.approx(np.sqrt(5 * 17 / 3), rel=1e-14)
    x = np.column_stack([e * 1e-3, e * 1e-3, e * 1e-3, e])  # mm-sized translations, s in rad
    assert M.rmsc(x, s_unit="rad", t=T5) == pytest.approx(np.sqrt(4 * 17 / 3), rel=1e-14)
    assert M.rmsc_translation(x, t=T5) == pytest.approx(np.sqrt(3 * 17 / 3), rel=1e-14)
    ce = M.control_effort(T5, e)
    assert ce.duration == 3.0 and ce.total == pytest.approx(17.0) and ce.rms_total == pytest.approx(np.sqrt(17 / 3))
    assert M.iae(T5, -e).sum == pytest.approx(0.5 * 1 + 1.5 * 2 + 1 * 3)


def test_two_samples_integrate_and_one_column_is_a_column():
    assert M.iae([0.0, 2.0], [1.0, 3.0]).sum == 4.0  # the fewest samples that integrate
    assert M.control_effort([1.0, 2.0], [[2.0], [2.0]]).rms.tolist() == [2.0]
    np.testing.assert_array_equal(M.max_abs([[0.5], [-1.5]]), [1.5])
    assert isinstance(M.max_abs([0.5, -1.5]), float)
    assert M.rmsc_translation(np.zeros((2, 3))) == 0.0  # exactly three columns are enough


def test_integer_samples_are_read_as_floats():
    """Encoder counts arrive as small integers; their squares must not wrap around."""
    counts = np.array([100, -100, 100], dtype=np.int8)
    assert M.rms(counts) == 100.0
    assert M.max_abs(counts) == 100.0
    assert M.control_effort(np.array([0, 1, 2], dtype=np.int8), counts).total == pytest.approx(20000.0)


BAD = [
    (lambda: M.rms(np.zeros((3, 0))), "rms: e: expected samples as an (N,) or (N, n) array with N >= 1, got shape (3, 0)"),
    (lambda: M.rms([]), "rms: e: expected samples as an (N,) or (N, n) array with N >= 1, got shape (0,)"),
    (lambda: M.max_abs([[1.0, np.nan], [np.inf, 0.0], [0.0, 0.0]]), "max_abs: e: non-finite value(s) in sample(s) [0, 1]"),
    (lambda: M.rms(np.r_[np.zeros(3), np.full(12, np.nan)]),
     "rms: e: non-finite value(s) in sample(s) [3, 4, 5, 6, 7, 8, 9, 10, 11, 12]"),
    (lambda: M.rms([1.0, 2.0], t=[0.0, 1.0, 2.0]), "rms: t: expected a vector of 2 instants (one per sample), got shape (3,)"),
    (lambda: M.iae([0.0], [1.0]), "iae: t: need at least 2 samples to integrate over time, got 1"),
    (lambda: M.iae([0.0, np.nan, 1.0, np.inf], np.zeros(4)), "iae: t: non-finite instant(s) at index [1, 3]"),
    (lambda: M.iae([0.0, 1.0, 3.0, 2.0, 2.0], np.zeros(5)),
     "iae: t: instants must be strictly increasing (first offence at index 3)"),
    (lambda: M.iae([0.0, 0.5, 1.4, 2.0], np.zeros((4, 0))), "iae: e: expected samples as an (N,) or (N, n) array"),
    (lambda: M.control_effort([0.0, 1.0], np.zeros(3)), "control_effort: t: expected a vector of 3 instants"),
    (lambda: M.control_effort([0.0, 1.0], [np.nan, 0.0]), "control_effort: tau: non-finite value(s) in sample(s) [0]"),
    (lambda: M.rmsj(np.zeros(3), unit="grad"), "rmsj: unknown unit 'grad'; use one of rad, deg"),
    (lambda: M.rmsj([np.nan], unit="rad"), "rmsj: e_q: non-finite value(s) in sample(s) [0]"),
    (lambda: M.rmsj(np.zeros(2), t=[0.0, 0.0]), "rms: t: instants must be strictly increasing (first offence at index 1)"),
    (lambda: M.rmsc(np.zeros((3, 3))), "rmsc: e_x: expected an (N, 4) array, got shape (3, 3)"),
    (lambda: M.rmsc(np.zeros((2, 4)), s_unit="mm"), "rmsc s_unit: unknown unit 'mm'; use one of rad, deg"),
    (lambda: M.rmsc(np.zeros((2, 4)), length_unit="km"), "rmsc length_unit: unknown unit 'km'; use one of m, mm"),
    (lambda: M.rmsc(np.zeros((2, 4)), t=[0.0, -1.0]), "rms: t: instants must be strictly increasing"),
    (lambda: M.rmsc_translation(np.zeros((3, 2))), "rmsc_translation: e_x: expected at least 3 columns, got shape (3, 2)"),
    (lambda: M.rmsc_translation(np.zeros((2, 3)), length_unit=None), "rmsc_translation length_unit: unknown unit None"),
    (lambda: M.rmsc_translation(np.zeros((2, 3)), t=[1.0]), "rms: t: expected a vector of 2 instants"),
    (lambda: M.iae([0.0, 1.0], [0.0, np.inf]), "iae: e: non-finite value(s) in sample(s) [1]"),
    (lambda: M.max_abs(np.zeros((0, 2))), "max_abs: e: expected samples as an (N,) or (N, n) array with N >= 1"),
    (lambda: M.control_effort([2.0, 1.0], [0.0, 1.0]), "control_effort: t: instants must be strictly increasing"),
]


@pytest.mark.parametrize("call,words", BAD, ids=[w[:50] for _, w in BAD])
def test_metric_input_errors_name_the_metric_and_the_argument(call, words):
    with pytest.raises(InputError) as e:
        call()
    assert str(e.value).startswith(words), str(e.value)
