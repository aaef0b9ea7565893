"""parallel_dyn.simulation.sensors against its mutmut mutants (pyproject.toml [tool.mutmut]).

The encoders of a run checked against what they model: one count is a turn (2 pi rad) or a metre over
the counts and the joint's reduction (the counts are on the motor shaft); a reading is the nearest count
of true + noise, the noise the run's seeded stream (the same numbers a second generator of that seed
draws); an exact joint beside quantised ones keeps its value; the filtered difference is the first-order
low-pass of (q - q_prev) / dt with pole exp(-2 pi fc dt), so a constant speed is reached as
1 - exp(-2 pi fc t). The Wide-Open robot's actuators are revolute and prismatic alike."""
from types import SimpleNamespace

import numpy as np
import pytest

import parallel_dyn as pd
from parallel_dyn.simulation.options import Sensors
from parallel_dyn.simulation.sensors import Encoders

DT = 1e-3


@pytest.fixture(scope="module")
def wide_open():
    return pd.load("wide_open")  # actuators R P R P R P


def _robot(r, reduction):
    return SimpleNamespace(n_act=r.n_act, actuated_joints=r.actuated_joints, reduction=np.asarray(reduction, float))


def _encoders(r, reduction=None, rng=None, **sensors):
    red = np.ones(r.n_act) if reduction is None else reduction
    return Encoders(Sensors(**sensors), _robot(r, red), r.model, DT, rng or np.random.default_rng(0))


def test_one_count_is_a_turn_or_a_metre_over_the_counts_on_the_motor_shaft(wide_open):
    red = np.array([2.0, -3.0, 5.0, 1.0, -1.0, 4.0])  # a negative reduction turns the other way, same count
    e = _encoders(wide_open, red, counts_per_rev=4096, counts_per_m=1e5)
    revolute = np.array([1, 0, 1, 0, 1, 0], bool)
    expected = np.where(revolute, 2 * np.pi / (4096 * np.abs(red)), 1.0 / (1e5 * np.abs(red)))
    np.testing.assert_allclose(e.resolution, expected, rtol=1e-15)
    assert e.quantize


def test_exact_sensors_have_no_resolution_and_return_the_truth(wide_open):
    e = _encoders(wide_open)
    assert not e.quantize and np.all(e.resolution == 0)
    q = np.linspace(-1.3, 0.7, 6)
    out = e.measure(q)
    np.testing.assert_array_equal(out, q)
    # the exact velocity is the true one
    va = np.arange(6.0)
    assert e.velocity(np.zeros(6), q, q, va) is va


def test_a_reading_is_the_nearest_count_and_an_exact_joint_keeps_its_value(wide_open):
    e = _encoders(wide_open, counts_per_rev=1000)  # prismatic joints exact (no counts_per_m)
    res = 2 * np.pi / 1000
    q = np.array([0.4 * res, 0.123456, 2.6 * res, -0.987654, -1.4 * res, 0.5])
    out = e.measure(q)
    np.testing.assert_allclose(out[[0, 2, 4]], [0.0, 3 * res, -res], atol=1e-15)
    np.testing.assert_array_equal(out[[1, 3, 5]], q[[1, 3, 5]])
    assert out is not q
    # all joints quantised: every reading is a whole number of counts, within half a count of the truth
    e = _encoders(wide_open, counts_per_rev=1000, counts_per_m=1e4)
    q = np.random.default_rng(3).uniform(-1, 1, 6)
    out = e.measure(q)
    k = out / e.resolution
    np.testing.assert_allclose(k, np.rint(k), atol=1e-9)
    assert np.all(np.abs(out - q) <= 0.5 * e.resolution + 1e-15)


def test_noise_is_the_runs_seeded_stream_with_its_standard_deviation(wide_open):
    e = _encoders(wide_open, rng=np.random.default_rng(7), noise_std=0.01)
    q = np.zeros(6)
    drawn = np.array([e.measure(q) for _ in range(3)])
    ref = np.random.default_rng(7)
    np.testing.assert_allclose(drawn, [ref.normal(0.0, 0.01, 6) for _ in range(3)], rtol=1e-15)
    # the table for a loop that runs elsewhere: the next draws, in order
    table = e.noise_table(4)
    np.testing.assert_allclose(table, ref.normal(0.0, 0.01, (4, 6)), rtol=1e-15)
    assert _encoders(wide_open).noise_table(4) is None
    big = _encoders(wide_open, rng=np.random.default_rng(1), noise_std=0.5).noise_table(20000)
    assert abs(big.std() - 0.5) < 0.01 and abs(big.mean()) < 0.01


def test_filtered_difference_reaches_a_constant_speed_as_a_first_order_lag(wide_open):
    fc = 50.0
    e = _encoders(wide_open, velocity="difference", velocity_cutoff_hz=fc)
    assert abs(e.alpha - (1 - np.exp(-2 * np.pi * fc * DT))) < 1e-15
    speed = np.array([1.0, -2.0, 0.5, 0.0, 3.0, -1.0])
    vm, q_prev = np.zeros(6), np.zeros(6)
    for k in range(1, 31):
        q = speed * k * DT
        out = e.velocity(vm, q, q_prev, np.full(6, np.nan))  # the true velocity is not read
        assert out is vm  # updated in place
        q_prev = q
    np.testing.assert_allclose(vm, speed * (1 - np.exp(-2 * np.pi * fc * 30 * DT)), rtol=1e-12)


def test_exact_sensors_draw_nothing_from_the_runs_stream(wide_open):
    """Without noise a reading takes no number from the run's seeded stream (its other users, e.g. the
    compiled loop's noise table, see the same numbers in the same order)."""
    rng = np.random.default_rng(11)
    e = _encoders(wide_open, rng=rng, counts_per_rev=1000)
    e.measure(np.zeros(6))
    assert rng.normal() == np.random.default_rng(11).normal()


def test_a_reading_beside_exact_joints_raises_no_floating_point_warning(wide_open):
    """Quantised and exact joints together: no division by a zero resolution on the way (numpy's
    RuntimeWarning turned into an error here)."""
    import warnings
    e = _encoders(wide_open, counts_per_rev=1000)  # the prismatic joints exact
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        out = e.measure(np.full(6, 0.3))
    assert np.isfinite(out).all()
