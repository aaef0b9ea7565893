"""Fast tests of parallel_dyn.controllers.filters (mutation testing: pyproject.toml [tool.mutmut]).

Closed forms: the ZOH discretisation of a/(s+a) is Ad = exp(-a dt), Bd = (1 - exp(-a dt)) / a, and its
step response at the samples is 1 - exp(-a k dt); (s+2)/(s+1) has y = 2 - exp(-t); the projection
operator's f(theta) = ((eps+1)|theta|^2 - theta_max^2) / (eps theta_max^2) is evaluated by hand."""
import numpy as np
import pytest

from parallel_dyn import InputError
from parallel_dyn.controllers import filters as F

DT = 1e-3


# --- zoh_state_space: the controllable canonical form and its exact discretisation ----------------------------

def test_zoh_of_a_first_order_lag():
    a = 5.0
    for num, den in (([a], [1.0, a]), ([2 * a], [2.0, 2 * a]), ([0.0, a], [1.0, a])):  # den[0] normalised
        Ad, Bd, Cd, Dd = F.zoh_state_space(num, den, DT)
        np.testing.assert_allclose(Ad, [[np.exp(-a * DT)]], rtol=1e-14)
        np.testing.assert_allclose(Bd, [[(1 - np.exp(-a * DT)) / a]], rtol=1e-12)
        np.testing.assert_allclose(Cd, [[a]], rtol=1e-15)
        assert Dd.tolist() == [[0.0]]


def test_zoh_of_a_second_order_filter_in_canonical_form():
    from scipy.linalg import expm
    b1, b0, a1, a0 = 3.0, 7.0, 4.0, 20.0  # (3 s + 7) / (s^2 + 4 s + 20)
    A = np.array([[-a1, -a0], [1.0, 0.0]])
    Ad, Bd, Cd, Dd = F.zoh_state_space([b1, b0], [1.0, a1, a0], DT)
    np.testing.assert_allclose(Ad, expm(A * DT), rtol=1e-13, atol=1e-16)
    # Bd = int_0^dt expm(A s) ds B = A^-1 (Ad - I) B
    np.testing.assert_allclose(Bd, np.linalg.solve(A, (expm(A * DT) - np.eye(2)) @ [[1.0], [0.0]]), rtol=1e-9)
    assert Cd.tolist() == [[b1, b0]] and Dd.tolist() == [[0.0]]
    # biproper (2 s^2 + 3 s + 7) / (s^2 + 4 s + 20): D = 2, C = [3 - 2 * 4, 7 - 2 * 20]
    Ad2, Bd2, Cd2, Dd2 = F.zoh_state_space([2.0, b1, b0], [1.0, a1, a0], DT)
    np.testing.assert_array_equal(Ad2, Ad)
    assert Cd2.tolist() == [[3.0 - 8.0, 7.0 - 40.0]] and Dd2.tolist() == [[2.0]]


def test_zoh_of_a_third_order_filter_matches_scipy_signal():
    from scipy import signal
    num, den = [1.0, 2.0, 30.0], [2.0, 8.0, 60.0, 100.0]
    ref = signal.cont2discrete(signal.tf2ss(num, den), DT, method="zoh")[:4]
    for mine, theirs in zip(F.zoh_state_space(num, den, DT), ref):
        np.testing.assert_allclose(mine, theirs, rtol=1e-12, atol=1e-18)


def test_zoh_of_a_pure_gain():
    Ad, Bd, Cd, Dd = F.zoh_state_space([3.0], [2.0], DT)
    assert Dd.tolist() == [[1.5]]
    assert Ad.shape == Bd.shape == Cd.shape == (1, 1)
    assert Bd.tolist() == [[0.0]] and Cd.tolist() == [[0.0]]


# --- LowPassFilter -------------------------------------------------------------------------------------------------

@pytest.mark.parametrize("num,den,dt,words", [
    ([1.0], [0.0, 0.0], DT, "filter: invalid transfer function num=[1.0], den=[]"),
    ([0.0], [1.0, 1.0], DT, "filter: invalid transfer function num=[], den=[1.0, 1.0]"),
    ([np.nan], [1.0, 1.0], DT, "filter: invalid transfer function num=[nan], den=[1.0, 1.0]"),
    ([1.0], [1.0, np.inf], DT, "filter: invalid transfer function num=[1.0], den=[1.0, inf]"),
    ([1.0, 2.0, 3.0], [1.0, 1.0], DT, "filter: improper transfer function (numerator degree 2 > denominator degree 1)"),
    ([1.0, 2.0], [0.0, 1.0], DT, "filter: improper transfer function (numerator degree 1 > denominator degree 0)"),
    ([1.0], [1.0, -2.0], DT, "filter: unstable or marginally stable continuous poles [2.0]"),
    ([1.0], [1.0, 0.0], DT, "filter: unstable or marginally stable continuous poles [0.0]"),  # an integrator
    ([1.0], [1.0, 3.0], 0.0, "filter: dt must be > 0, got 0.0"),
    ([1.0], [1.0, 3.0], -1e-3, "filter: dt must be > 0, got -0.001"),
    ([1.0], [1.0, 3.0], np.inf, "filter: dt must be > 0, got inf"),
    ([1.0], [1.0, 3.0], np.nan, "filter: dt must be > 0, got nan"),
])
def test_invalid_filters_are_refused_with_the_reason(num, den, dt, words):
    with pytest.raises(InputError) as e:
        F.LowPassFilter(num, den, n=1, dt=dt)
    assert str(e.value) == words


def test_one_stable_pole_among_unstable_ones_is_not_enough():
    with pytest.raises(InputError, match="unstable or marginally stable"):
        F.LowPassFilter([1.0], [1.0, 1.0, -2.0], n=1, dt=DT)  # poles 1 and -2


def test_first_order_step_response_on_three_channels():
    a = 5.0
    f = F.LowPassFilter([a], [1.0, a], n=3, dt=DT)
    assert f.n == 3 and isinstance(f.n, int) and f.dt == DT and f.order == 1
    amp = np.array([1.0, -2.0, 0.5])
    for k in range(50):
        y = f.step(amp)
        np.testing.assert_allclose(y, (1 - np.exp(-a * k * DT)) * amp, rtol=1e-12, atol=1e-15)
        # between steps, output() is Cd x[k+1]: the next sample (strictly proper: Dd = 0)
        np.testing.assert_allclose(f.output(), (1 - np.exp(-a * (k + 1) * DT)) * amp, rtol=1e-12, atol=1e-15)
    assert f.step(amp) is f.y  # the internal buffer (documented)
    assert f.dc_gain() == pytest.approx(1.0, rel=1e-12)
    f.reset()
    assert f.x.tolist() == [[0.0, 0.0, 0.0]] and f.y.tolist() == [0.0, 0.0, 0.0]
    assert f.output().tolist() == [0.0, 0.0, 0.0] and f.step(amp).tolist() == [0.0, 0.0, 0.0]


def test_leading_zeros_scalars_and_a_normalised_denominator():
    f = F.LowPassFilter([0.0, 0.0, 8.0], [0.0, 2.0, 8.0], n=1, dt=DT)  # = 4 / (s + 4)
    assert f.num.tolist() == [8.0] and f.den.tolist() == [2.0, 8.0]
    assert f.continuous_poles().tolist() == [-4.0]
    np.testing.assert_allclose(f.discrete_poles(), [np.exp(-4.0 * DT)], rtol=1e-14)
    for k in range(20):
        np.testing.assert_allclose(f.step(np.array([1.0])), [1 - np.exp(-4.0 * k * DT)], rtol=1e-12, atol=1e-15)
    g = F.LowPassFilter(8.0, [2.0, 8.0], n=1, dt=DT)  # a scalar numerator
    assert g.dc_gain() == pytest.approx(1.0, rel=1e-12)
    p = g.continuous_poles()
    p[0] = 99.0  # a copy: the filter's poles are untouched
    assert g.continuous_poles().tolist() == [-4.0] and g.poles.tolist() == [-4.0]


def test_biproper_filter_passes_the_input_through():
    """(s + 2) / (s + 1): a unit step gives 2 - exp(-t) at the samples, starting at 1 (the feedthrough)."""
    f = F.LowPassFilter([1.0, 2.0], [1.0, 1.0], n=2, dt=DT)
    assert f.Dd == 1.0 and f.dc_gain() == pytest.approx(2.0, rel=1e-12)
    u = np.array([1.0, -3.0])
    for k in range(30):
        np.testing.assert_allclose(f.step(u), (2 - np.exp(-k * DT)) * u, rtol=1e-12)


def test_pure_gain_filter():
    """C(s) = 3/2: one idle state (Ad = 1, Bd = Cd = 0, as tf2ss gives), DC gain 1.5."""
    f = F.LowPassFilter([3.0], [2.0], n=2, dt=DT)
    assert f.continuous_poles().size == 0 and f.dc_gain() == 1.5
    assert f.step(np.array([2.0, -4.0])).tolist() == [3.0, -6.0]
    assert f.step(np.array([1.0, 0.0])).tolist() == [1.5, 0.0]  # no memory


def test_second_order_poles_and_dc_gain():
    wn, zeta = 12.0, 0.5
    f = F.LowPassFilter([2 * wn**2], [1.0, 2 * zeta * wn, wn**2], n=1, dt=DT)  # DC gain 2
    assert f.order == 2 and f.dc_gain() == pytest.approx(2.0, rel=1e-9)
    p = -zeta * wn + 1j * wn * np.sqrt(1 - zeta**2)
    np.testing.assert_allclose(np.sort_complex(f.discrete_poles()), np.sort_complex(np.exp(np.array([p, p.conjugate()]) * DT)),
                               rtol=1e-12)


# --- projection operators ------------------------------------------------------------------------------------------

def test_proj_by_hand():
    tmax, eps = 2.0, 0.5  # f = (1.5 |th|^2 - 4) / 2
    th = np.array([2.0, 0.0])  # on the bound: f = 1, the outward part is removed
    assert F.proj(th, np.array([3.0, 1.0]), tmax, eps).tolist() == [0.0, 1.0]
    th = np.array([2.0, 0.0]) * np.sqrt(10 / 12)  # |th|^2 = 10/3: f = 0.5
    np.testing.assert_allclose(F.proj(th, np.array([3.0, 1.0]), tmax, eps), [1.5, 1.0], rtol=1e-14)
    # inward or tangent: unchanged, as a new array
    for y in (np.array([-3.0, 1.0]), np.array([0.0, 1.0])):
        out = F.proj(th, y, tmax, eps)
        assert out.tolist() == y.tolist() and out is not y
    inner = np.array([1.0, 0.0])  # f = (1.5 - 4) / 2 < 0
    y = np.array([3.0, 1.0])
    out = F.proj(inner, y, tmax, eps)
    assert out.tolist() == [3.0, 1.0] and out is not y


def test_proj_default_eps_is_a_tenth():
    th = np.array([0.0, 1.0])  # tmax 1, eps 0.1: f = (1.1 - 1) / 0.1 = 1
    np.testing.assert_allclose(F.proj(th, np.array([1.0, 2.0]), 1.0), [1.0, 0.0], atol=1e-12)
    th = np.array([0.0, np.sqrt(1.05 / 1.1)])  # f = 0.5
    np.testing.assert_allclose(F.proj(th, np.array([1.0, 2.0]), 1.0), [1.0, 1.0], rtol=1e-12)


def test_proj_box_by_hand():
    th = np.array([1.0, 0.5, -1.0, 1.0])
    y = np.array([1.0, 1.0, -1.0, -1.0])
    out = F.proj_box(th, y, 1.0)  # f = [1, < 0, 1, 1]; outward where th_i y_i > 0: components 0 and 2
    np.testing.assert_allclose(out, [0.0, 1.0, 0.0, -1.0], atol=1e-15)
    assert out is not y and y.tolist() == [1.0, 1.0, -1.0, -1.0]
    # a vector bound and f = 0.5: (1.5 th^2 - tmax^2) / (0.5 tmax^2) = 0.5 at th^2 = tmax^2 5/6
    tmax = np.array([2.0, 4.0])
    th = tmax * np.sqrt(5 / 6)
    np.testing.assert_allclose(F.proj_box(th, np.array([2.0, 6.0]), tmax, 0.5), [1.0, 3.0], rtol=1e-12)
    np.testing.assert_allclose(F.proj_box(-th, np.array([-2.0, 6.0]), tmax, 0.5), [-1.0, 6.0], rtol=1e-12)


def test_proj_update_norm_steps_and_clips_radially():
    th = np.zeros(2)
    assert F.proj_update(th, np.array([3.0, 4.0]), 0.1, 10.0) is None
    np.testing.assert_allclose(th, [0.3, 0.4], rtol=1e-14)  # in place
    th = np.array([0.6, 0.0])  # f < 0: a plain Euler step to 10.6, clipped back to the bound
    F.proj_update(th, np.array([10.0, 0.0]), 1.0, 1.0)
    np.testing.assert_allclose(th, [1.0, 0.0], rtol=1e-14)
    th = np.array([0.8, 0.8])  # |th| = 1.13 > 1 with no update: clipped radially (kind="norm" is the default)
    F.proj_update(th, np.zeros(2), 1.0, 1.0)
    np.testing.assert_allclose(th, [np.sqrt(0.5), np.sqrt(0.5)], rtol=1e-14)
    th = np.array([0.0, 1.0])  # on the bound, eps 0.5: f = (1.5 - 1) / 0.5 = 1, outward part removed
    F.proj_update(th, np.array([2.0, 5.0]), 0.1, 1.0, eps=0.5)
    np.testing.assert_allclose(th, [0.2 / np.sqrt(1.04), 1.0 / np.sqrt(1.04)], rtol=1e-14)


def test_proj_update_box_clips_per_component():
    th = np.array([0.8, 0.8])
    F.proj_update(th, np.zeros(2), 1.0, 1.0, kind="box")
    assert th.tolist() == [0.8, 0.8]  # inside the box: no radial clipping
    th = np.array([0.5, -0.5])
    F.proj_update(th, np.array([10.0, -10.0]), 1.0, np.array([1.0, 2.0]), kind="box")
    assert th.tolist() == [1.0, -2.0]
    th = np.array([1.0, 0.0])  # eps 0.5 on the bound: f = 1, the outward component stops
    F.proj_update(th, np.array([3.0, 1.0]), 0.1, 1.0, eps=0.5, kind="box")
    np.testing.assert_allclose(th, [1.0, 0.1], rtol=1e-14)


def test_integer_coefficients_are_read_as_floats():
    with pytest.raises(InputError) as e:
        F.LowPassFilter([1], [0, 0], n=1, dt=DT)
    assert str(e.value) == "filter: invalid transfer function num=[1.0], den=[]"
    with pytest.raises(InputError) as e:
        F.LowPassFilter([0], [1, 2], n=1, dt=DT)
    assert str(e.value) == "filter: invalid transfer function num=[], den=[1.0, 2.0]"
    f = F.LowPassFilter([4], [1, 4], n=1, dt=DT)
    assert f.num.dtype == f.den.dtype == np.float64
    assert f.num.tolist() == [4.0] and f.den.tolist() == [1.0, 4.0]


def test_proj_box_default_eps_is_a_tenth():
    th = np.array([np.sqrt(1.05 / 1.1), 0.5])  # tmax 1, eps 0.1: f = [0.5, < 0]
    np.testing.assert_allclose(F.proj_box(th, np.array([2.0, 2.0]), 1.0), [1.0, 2.0], rtol=1e-12)


def test_proj_box_with_zero_updates_is_quiet():
    """A zero update component (an estimate at rest) is left at zero, without a floating-point warning."""
    import warnings
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        out = F.proj_box(np.array([1.0, 0.0, -1.0]), np.array([0.0, 0.0, 0.0]), 1.0)
    assert out.tolist() == [0.0, 0.0, 0.0]


def test_a_numerator_ending_in_zero_is_kept():
    """s / (s + 1), a high-pass filter: only leading zeros are trimmed; a unit step gives exp(-t)."""
    f = F.LowPassFilter([1.0, 0.0], [1.0, 1.0], n=1, dt=DT)
    assert f.num.tolist() == [1.0, 0.0] and f.dc_gain() == pytest.approx(0.0, abs=1e-12)
    for k in range(20):
        np.testing.assert_allclose(f.step(np.array([1.0])), [np.exp(-k * DT)], rtol=1e-12)


def test_proj_removes_a_small_outward_part_too():
    th = np.array([2.0, 0.0])  # on the bound (tmax 2, eps 0.5: f = 1); theta . y = 0.2
    np.testing.assert_allclose(F.proj(th, np.array([0.1, 1.0]), 2.0, 0.5), [0.0, 1.0], atol=1e-15)


def test_proj_update_default_eps_is_a_tenth():
    r = np.sqrt(1.05 / 1.1)  # tmax 1, eps 0.1: f = 0.5, Proj([0, r], [1, 2]) = [1, 1] (see test_proj_default_eps)
    th = np.array([0.0, r])
    F.proj_update(th, np.array([1.0, 2.0]), 0.01, 1.0)
    step = np.array([0.01, r + 0.01])
    np.testing.assert_allclose(th, step / max(1.0, np.linalg.norm(step)), rtol=1e-12)
    th = np.array([r])  # box: f = 0.5, Proj = 2 * (1 - 0.5) = 1
    F.proj_update(th, np.array([2.0]), 0.01, 1.0, kind="box")
    np.testing.assert_allclose(th, [r + 0.01], rtol=1e-12)


def test_proj_update_passes_eps_on():
    r = np.sqrt(5 / 6)  # tmax 1, eps 0.5: f = (1.5 * 5/6 - 1) / 0.5 = 0.5 (with eps 0.1, f < 0)
    th = np.array([0.0, r])
    F.proj_update(th, np.array([1.0, 2.0]), 0.01, 1.0, eps=0.5)  # Proj = [1, 2 - 0.5 * 2] = [1, 1]
    np.testing.assert_allclose(th, [0.01, r + 0.01], rtol=1e-12)
    th = np.array([r])
    F.proj_update(th, np.array([2.0]), 0.01, 1.0, eps=0.5, kind="box")  # Proj = 2 * (1 - 0.5)
    np.testing.assert_allclose(th, [r + 0.01], rtol=1e-12)
