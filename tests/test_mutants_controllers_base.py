"""Fast tests of controllers/base.py and controllers/models.py against their mutmut mutants
(pyproject.toml [tool.mutmut]): the parameter helpers' conversions, the boundaries of their checks
(symmetry to 1e-12 relative to the largest entry, eigenvalues at 0), the Controller's input checks and
buffers, the registry, the model wrappers, and the exact words of every message. The control laws are
in tests/test_mutants_controllers_a.py. Equivalent mutants: tools/equivalent_mutants.md."""
import dataclasses
from types import SimpleNamespace

import numpy as np
import pytest

from parallel_dyn import controllers as ctl
from parallel_dyn.controllers import base as B
from parallel_dyn.errors import InputError, UnknownNameError


def words(fn, *args, **kwargs):
    with pytest.raises(InputError) as e:
        fn(*args, **kwargs)
    return str(e.value)


# --- as_matrix ---------------------------------------------------------------------------------------

def test_as_matrix_builds_scalar_diagonal_and_full_gains():
    np.testing.assert_array_equal(B.as_matrix(3, 2, "K"), [[3.0, 0.0], [0.0, 3.0]])
    np.testing.assert_array_equal(B.as_matrix([1, 2, 3], 3, "K"), np.diag([1.0, 2.0, 3.0]))
    A = np.array([[2.0, 1.0], [1.0, 2.0]])
    m = B.as_matrix(A, 2, "K")
    np.testing.assert_array_equal(m, A)
    m[0, 0] = 7.0
    assert A[0, 0] == 2.0  # a copy: the caller's array is not the gain
    assert B.as_matrix(0.0, 1, "K").dtype == float


@pytest.mark.parametrize("value,msg", [
    ("abc", "K: expected numbers, got 'abc'"),
    ({"a": 1}, "K: expected numbers, got {'a': 1}"),
    ([1.0, 2.0, 3.0], "K: expected a scalar, a vector of length 2 or an (2, 2) matrix, got shape (3,)"),
    (np.ones((2, 3)), "K: expected a scalar, a vector of length 2 or an (2, 2) matrix, got shape (2, 3)"),
    ([1.0, np.inf], "K: non-finite entries"),
    (np.nan, "K: non-finite entries"),
    ([[1.0, 2.0], [0.0, 1.0]], "K: must be symmetric"),
    (-1.25, "K: gains must be >= 0 (smallest eigenvalue -1.25)"),
    ([2.0, -1.234567891], "K: gains must be >= 0 (smallest eigenvalue -1.23457)"),
])
def test_as_matrix_refuses_with_the_reason(value, msg):
    assert words(B.as_matrix, value, 2, "K") == msg


def test_as_matrix_symmetry_tolerance_is_1e_12_relative_to_the_largest_entry():
    ok = B.as_matrix  # accepted: returned unchanged
    ok([[1.0, 0.9e-12], [0.0, 1.0]], 2, "K")  # |asymmetry| 0.9e-12 <= 1e-12 (atol, entries <= 1)
    assert words(ok, [[1.0, 2e-12], [0.0, 1.0]], 2, "K") == "K: must be symmetric"
    ok([[1e6, 5e-7], [0.0, 1e6]], 2, "K")  # atol 1e-12 * 1e6 = 1e-6 for a zero entry against 5e-7
    assert words(ok, [[1e6, 2e-6], [0.0, 1e6]], 2, "K") == "K: must be symmetric"
    ok([[4.0, 2.0 + 5e-12], [2.0, 4.0]], 2, "K")  # 5e-12 <= 4e-12 (atol) + 1e-12 * 2 (rtol)
    assert words(ok, [[4.0, 2.0 + 7e-12], [2.0, 4.0]], 2, "K") == "K: must be symmetric"


def test_as_matrix_kinds():
    # psd: a zero eigenvalue is allowed; pd: it is not
    np.testing.assert_array_equal(B.as_matrix([[1.0, 1.0], [1.0, 1.0]], 2, "K"), [[1.0, 1.0], [1.0, 1.0]])
    assert words(B.as_matrix, [0.0, 2.0], 2, "L", kind="pd") == "L: must be positive definite (smallest eigenvalue 0)"
    assert words(B.as_matrix, -0.5, 2, "L", kind="pd") == "L: must be positive definite (smallest eigenvalue -0.5)"
    B.as_matrix(1e-300, 2, "L", kind="pd")
    # hurwitz: not symmetric, eigenvalue real parts < 0
    A = np.array([[-1.0, 5.0], [0.0, -0.5]])
    np.testing.assert_array_equal(B.as_matrix(A, 2, "A", kind="hurwitz"), A)
    assert (words(B.as_matrix, [[-1.0, 5.0], [0.0, 0.0]], 2, "A", kind="hurwitz")
            == "A: must be Hurwitz (all eigenvalues with negative real part); largest real part 0")
    assert (words(B.as_matrix, [-1.0, 0.75], 2, "A", kind="hurwitz")
            == "A: must be Hurwitz (all eigenvalues with negative real part); largest real part 0.75")
    B.as_matrix(-1e-300, 2, "A", kind="hurwitz")
    # any: nothing but shape and finiteness
    np.testing.assert_array_equal(B.as_matrix([[1.0, 2.0], [-3.0, -4.0]], 2, "A", kind="any"),
                                  [[1.0, 2.0], [-3.0, -4.0]])


# --- as_vector, positive_scalar, choice --------------------------------------------------------------

def test_as_vector():
    np.testing.assert_array_equal(B.as_vector(2, 3, "k"), [2.0, 2.0, 2.0])
    v = np.array([1.0, -2.0])
    out = B.as_vector(v, 2, "k")
    np.testing.assert_array_equal(out, v)
    out[0] = 9.0
    assert v[0] == 1.0  # a copy
    assert B.as_vector(0, 1, "k", nonneg=True).dtype == float
    np.testing.assert_array_equal(B.as_vector([1e-300, 0.5], 2, "k", positive=True), [1e-300, 0.5])
    np.testing.assert_array_equal(B.as_vector([0.0, 0.5], 2, "k", nonneg=True), [0.0, 0.5])
    np.testing.assert_array_equal(B.as_vector([-1.0, 0.5], 2, "k"), [-1.0, 0.5])  # neither: anything finite


@pytest.mark.parametrize("value,kw,msg", [
    ("fast", {}, "k: expected numbers, got 'fast'"),
    ({"a": 1}, {"nonneg": True}, "k: expected numbers, got {'a': 1}"),
    ([1.0, 2.0, 3.0], {}, "k: expected a scalar or a vector of length 2, got shape (3,)"),
    (np.eye(2), {}, "k: expected a scalar or a vector of length 2, got shape (2, 2)"),
    ([1.0, np.nan], {}, "k: non-finite entries"),
    (np.inf, {"positive": True}, "k: non-finite entries"),
    ([0.0, 1.0], {"positive": True}, "k: must be > 0, got [0.0, 1.0]"),
    ([-1.0, 1.0], {"nonneg": True}, "k: gains must be >= 0, got [-1.0, 1.0]"),
])
def test_as_vector_refuses_with_the_reason(value, kw, msg):
    assert words(B.as_vector, value, 2, "k", **kw) == msg


def test_a_gain_vector_that_is_not_numbers_is_refused_naming_the_controller():
    """(Was a bare ValueError from numpy: as_vector did not catch it as as_matrix does.)"""
    model = ctl.FunctionModel(lambda qa, va: (np.eye(2), Z2, Z2))
    assert (words(ctl.create, "sliding_mode", {"K": "fast"}, 2, 1e-3, model)
            == "controller 'sliding_mode': K [switching gain]: expected numbers, got 'fast'")


def test_an_integer_vector_becomes_floats():
    """as_vector's result is a float array: an integer initial estimate can then be adapted in place."""
    v = B.as_vector([1, 2], 2, "k")
    assert v.dtype == float and v.tolist() == [1.0, 2.0]
    fn = lambda qa, va, aa: np.array([[1.0, 0.0], [0.0, 1.0]])  # noqa: E731
    c = ctl.create("slotine_li", {"Gamma": 1.0, "p_hat0": [1, 2]}, 2, 1e-3, ctl.FunctionRegressorModel(fn, [1.0, 1.0]))
    c.compute(0.0, ctl.Measurement(Z2, Z2), ref2())
    assert np.all(c.signals()["p_hat"] != [1.0, 2.0])


def test_positive_scalar_and_choice():
    assert B.positive_scalar("2.5", "dt") == 2.5 and isinstance(B.positive_scalar(3, "dt"), float)
    assert B.positive_scalar(1e-300, "dt") == 1e-300
    assert words(B.positive_scalar, "x", "dt [s]") == "dt [s]: expected a positive number, got 'x'"
    assert words(B.positive_scalar, None, "dt [s]") == "dt [s]: expected a positive number, got None"
    for bad in (0.0, -1, np.inf, np.nan):
        assert words(B.positive_scalar, bad, "dt [s]") == f"dt [s]: must be a finite number > 0, got {bad!r}"
    assert B.choice("box", ("norm", "box"), "projection") == "box"
    assert (words(B.choice, "max", ("norm", "box"), "projection")
            == "projection: must be one of ['norm', 'box'], got 'max'")


# --- Controller ------------------------------------------------------------------------------------------

@dataclasses.dataclass
class ProbeParams:
    gain: float = 2.0

    def validate(self, n_act, dt):
        if self.gain < 0:
            raise InputError(f"gain: must be >= 0, got {self.gain}")


class Probe(B.Controller):
    """tau = gain * (ref.qa - qa) + extra["bias"] (not registered)."""

    name = "probe"
    Params = ProbeParams

    def _setup(self):
        self.k = float(self.params.gain)
        self.state = np.zeros(self.n_act)

    def reset(self):
        self.state[:] = 0.0

    def _compute(self, t, qa, va, ref):
        np.multiply(self.k, ref.qa - qa, out=self._tau)
        self._tau += self._extra.get("bias", 0.0)
        self.state += 1.0
        self.t_seen = t
        return self._tau

    def _signals(self):
        return {"state": self.state, "count": np.array([int(self.state[0])])}


class ModelProbe(Probe):
    name = "model_probe"
    needs_model = True

    def _compute(self, t, qa, va, ref):
        M, c, g = self._model(qa, va)
        np.dot(M, ref.aa, out=self._tau)
        self._tau += c + g
        return self._tau


def lin(M, c, g):
    return ctl.FunctionModel(lambda qa, va: (M, c, g))


Z2 = np.zeros(2)


def ref2(qa=(1.0, 2.0), va=Z2, aa=Z2, **kw):
    return ctl.Reference(np.asarray(qa, float), np.asarray(va, float), np.asarray(aa, float), **kw)


def test_a_controller_is_built_from_its_params_and_computes_a_new_array():
    c = Probe({"gain": 3.0}, 2, 1e-3)
    assert c.n_act == 2 and isinstance(c.n_act, int) and c.dt == 1e-3 and c.params == ProbeParams(3.0)
    assert c.model is None and c.output.shape == (2,)
    tau = c.compute(0.0, ctl.Measurement(Z2, Z2), ref2())
    np.testing.assert_array_equal(tau, [3.0, 6.0])
    assert tau is not c.output
    np.testing.assert_array_equal(c.output, tau)  # the buffer holds the last command
    assert Probe().n_act == 1 and Probe().dt == 1e-4  # the defaults
    c.compute(2.5, ctl.Measurement(Z2, Z2), ref2())
    assert c.t_seen == 2.5
    c.compute_trusted(-1.0, Z2, Z2, ref2())
    assert c.t_seen == -1.0
    c2 = Probe(None, np.int64(1), 1)  # numpy integers, an integer dt
    assert c2.n_act == 1 and type(c2.n_act) is int and c2.dt == 1.0 and c2.params == ProbeParams()
    p = ProbeParams(5.0)
    c3 = Probe(p, 2)
    assert c3.params == p and c3.params is not p  # its own copy
    assert c3.dt == 1e-4


def test_the_measurements_extra_sensors_reach_the_law():
    c = Probe(None, 2)
    tau = c.compute(0.0, ctl.Measurement(Z2, Z2, {"bias": 0.5}), ref2())
    np.testing.assert_array_equal(tau, [2.5, 4.5])
    out = c.compute_trusted(0.0, Z2, Z2, ref2(), {"bias": -1.0})
    assert out is c.output
    np.testing.assert_array_equal(out, [1.0, 3.0])
    np.testing.assert_array_equal(c.compute_trusted(0.0, Z2, Z2, ref2()), [2.0, 4.0])  # extra=None: none
    np.testing.assert_array_equal(c.compute(0.0, ctl.Measurement(Z2, Z2), ref2()), [2.0, 4.0])


def test_signals_are_copies_unless_asked_for_the_live_buffers():
    c = Probe(None, 2)
    c.compute(0.0, ctl.Measurement(Z2, Z2), ref2())
    s = c.signals()
    np.testing.assert_array_equal(s["state"], [1.0, 1.0])
    assert s["count"].dtype == float and s["count"].tolist() == [1.0]  # float copies, even of integers
    assert c.signals(copy=False)["count"].dtype != float
    s["state"][:] = 7.0
    np.testing.assert_array_equal(c.signals()["state"], [1.0, 1.0])
    live = c.signals(copy=False)
    assert live["state"] is c.state
    assert Probe.has_signals() and not ctl.get("pd").has_signals() and ctl.get("pd")(None, 2).signals() == {}


@pytest.mark.parametrize("n_act,msg", [
    (0, "controller 'probe': n_act must be a positive integer, got 0"),
    (True, "controller 'probe': n_act must be a positive integer, got True"),
    (2.0, "controller 'probe': n_act must be a positive integer, got 2.0"),
    (np.int64(-1), "controller 'probe': n_act must be a positive integer, got np.int64(-1)"),
])
def test_n_act_must_be_a_positive_integer(n_act, msg):
    assert words(Probe, None, n_act) == msg


def test_construction_errors_name_the_controller():
    assert words(Probe, None, 2, 0.0) == "controller 'probe': dt [s]: must be a finite number > 0, got 0.0"
    assert words(Probe, None, 2, "x") == "controller 'probe': dt [s]: expected a positive number, got 'x'"
    assert words(Probe, {"gain": -1.0}, 2) == "controller 'probe': gain: must be >= 0, got -1.0"
    assert words(Probe, {"gain": 1.0, "Kp": 2.0}, 2) == "controller 'probe': unknown parameter 'Kp' (known: gain)"
    assert words(ctl.create, "pd", {"gamma": 1.0}, 2) == "controller 'pd': unknown parameter 'gamma' (known: Kp, Kd)"
    assert (words(Probe, [1.0], 2)
            == "controller 'probe': params must be a ProbeParams, a dict or None, got list")
    assert (words(ModelProbe, None, 2)
            == "controller 'model_probe' needs a nominal model (an object with dynamics(qa, va) -> (M, c, g); "
               "see FunctionModel)")
    assert (words(ModelProbe, None, 2, 1e-3, lambda qa, va: None)
            == "controller 'model_probe': model must have a method dynamics(qa, va) -> (M, c, g); got function "
               "(wrap functions in FunctionModel)")
    model = lin(np.eye(2), Z2, Z2)
    assert ModelProbe(None, 2, 1e-3, model).model is model


@pytest.mark.filterwarnings("ignore:overflow encountered:RuntimeWarning")  # the sum of 1e308 + 1e308
def test_compute_checks_every_input_by_name():
    c = Probe(None, 2)
    m, r = ctl.Measurement(Z2, Z2), ref2()
    bad3, nan = np.zeros(3), np.array([0.0, np.nan])
    cases = [
        (ctl.Measurement(bad3, Z2), r, "meas.qa must have shape (2,), got (3,)"),
        (ctl.Measurement(Z2, bad3), r, "meas.va must have shape (2,), got (3,)"),
        (m, ref2(qa=bad3), "ref.qa must have shape (2,), got (3,)"),
        (m, ref2(va=bad3), "ref.va must have shape (2,), got (3,)"),
        (m, ref2(aa=bad3), "ref.aa must have shape (2,), got (3,)"),
        (m, ref2(tau_ff=bad3), "ref.tau_ff must have shape (2,), got (3,)"),
        (ctl.Measurement(nan, Z2), r, "meas.qa has non-finite entries: [0.0, nan]"),
        (ctl.Measurement(Z2, nan), r, "meas.va has non-finite entries: [0.0, nan]"),
        (m, ref2(qa=nan), "ref.qa has non-finite entries: [0.0, nan]"),
        (m, ref2(va=np.array([np.inf, 0.0])), "ref.va has non-finite entries: [inf, 0.0]"),
        (m, ref2(aa=nan), "ref.aa has non-finite entries: [0.0, nan]"),
        (m, ref2(tau_ff=nan), "ref.tau_ff has non-finite entries: [0.0, nan]"),
    ]
    for meas, ref, msg in cases:
        assert words(c.compute, 0.0, meas, ref) == f"controller 'probe': {msg}"
    assert words(c.compute, np.nan, m, r) == "controller 'probe': non-finite time t=nan"
    assert words(c.compute, np.inf, m, r) == "controller 'probe': non-finite time t=inf"
    # finite entries whose sum overflows are finite; lists are arrays
    big = np.array([1e308, 1e308])
    np.testing.assert_array_equal(c.compute(0.0, ctl.Measurement(Z2, big), ref2(aa=big, tau_ff=big)), [2.0, 4.0])
    np.testing.assert_array_equal(c.compute(1.0, ctl.Measurement([0, 1], [0, 0]), ref2()), [2.0, 2.0])


def test_reset_is_called_at_construction_and_repr():
    c = Probe(None, 2)
    c.state[:] = 3.0
    c.reset()
    np.testing.assert_array_equal(c.state, 0.0)
    assert repr(ctl.create("pd", None, 2, 1e-3)) == "PD(n_act=2, dt=0.001, params=PDParams(Kp=3900.0, Kd=6.0))"


def test_the_nominal_model_is_checked_for_shape_and_finiteness():
    M, c, g = np.array([[2.0, 1.0], [1.0, 3.0]]), np.array([0.5, -0.5]), np.array([1.0, 2.0])
    p = ModelProbe(None, 2, 1e-3, lin([[2, 1], [1, 3]], [0.5, -0.5], [1, 2]))  # lists and integers are arrays
    np.testing.assert_allclose(p.compute(0.0, ctl.Measurement(Z2, Z2), ref2(aa=[1.0, -1.0])),
                               M @ [1.0, -1.0] + c + g, rtol=1e-15)
    shape = "nominal model returned shapes M{}, c{}, g{}; expected (2, 2), (2,), (2,)"
    for model, msg in [
        (lin(np.eye(3), c, g), shape.format((3, 3), (2,), (2,))),
        (lin(M, np.zeros(3), g), shape.format((2, 2), (3,), (2,))),
        (lin(M, c, np.zeros(1)), shape.format((2, 2), (2,), (1,))),
        (lin(np.full((2, 2), np.nan), c, g), "nominal model returned non-finite values"),
        (lin(M, np.array([np.inf, 0.0]), g), "nominal model returned non-finite values"),
        (lin(M, c, np.array([0.0, np.nan])), "nominal model returned non-finite values"),
    ]:
        assert words(ModelProbe(None, 2, 1e-3, model).compute, 0.0, ctl.Measurement(Z2, Z2), ref2()) == \
            f"controller 'model_probe': {msg}"


# --- registry ----------------------------------------------------------------------------------------------

def test_registry():
    assert ctl.names() == sorted(ctl.names()) and {"pd", "computed_torque", "slotine_li"} <= set(ctl.names())
    assert ctl.get("pd") is B._REGISTRY["pd"] and ctl.get("pd").name == "pd"
    available = ", ".join(sorted(B._REGISTRY))
    for bad in ("lqr", ["pd"]):
        with pytest.raises(UnknownNameError) as e:
            ctl.get(bad)
        assert str(e.value) == f"unknown controller {bad!r}; available: {available}"
    model = lin(np.eye(3), np.zeros(3), np.zeros(3))
    c = ctl.create("pd_gravity", {"Kp": 5.0}, 3, 2e-3, model)
    assert type(c).__name__ == "PDGravity" and c.n_act == 3 and c.dt == 2e-3 and c.model is model
    np.testing.assert_array_equal(c.Kp, 5.0 * np.eye(3))
    d = ctl.create("pd")
    assert d.n_act == 1 and d.dt == 1e-4 and d.model is None


def test_register_refuses_a_nameless_class_and_a_taken_name():
    pd_cls = ctl.get("pd")
    assert B.register(pd_cls) is pd_cls  # the same class again: a no-op
    with pytest.raises(ValueError) as e:
        B.register(type("Nameless", (Probe,), {"name": ""}))
    assert str(e.value) == "Nameless has no `name`"
    with pytest.raises(ValueError) as e:
        B.register(type("Impostor", (Probe,), {"name": "pd"}))
    assert str(e.value) == "controller name 'pd' already registered by PD"
    assert ctl.get("pd") is pd_cls
    fresh = type("Fresh", (Probe,), {"name": "test_mutants_fresh_probe"})
    try:
        assert B.register(fresh) is fresh and ctl.get("test_mutants_fresh_probe") is fresh
        assert "test_mutants_fresh_probe" in ctl.names()
    finally:
        B._REGISTRY.pop("test_mutants_fresh_probe", None)


# --- models ------------------------------------------------------------------------------------------------

def test_function_model_takes_a_tuple_or_an_object_with_M_c_g():
    M, c, g = np.eye(2), np.array([1.0, 2.0]), np.array([3.0, 4.0])
    seen = []
    fm = ctl.FunctionModel(lambda qa, va: seen.append((qa, va)) or (M, c, g))
    out = fm.dynamics("q", "v")
    assert out[0] is M and out[1] is c and out[2] is g and seen == [("q", "v")]
    obj = ctl.FunctionModel(lambda qa, va: SimpleNamespace(M=M, c=c, g=g, qa=qa))
    out = obj.dynamics(1, 2)
    assert out[0] is M and out[1] is c and out[2] is g and len(out) == 3
    assert isinstance(fm, ctl.NominalModel)
    assert words(ctl.FunctionModel, 3) == "FunctionModel needs a callable fn(qa, va), got int"


def test_function_regressor_model():
    fn = lambda qa, va, aa: ("Y", qa, va, aa)  # noqa: E731
    sl = lambda qa, va, vr, ar: ("Ysl",)  # noqa: E731
    p0 = [1, 2]
    m = ctl.FunctionRegressorModel(fn, p0)
    assert m.regressor(1, 2, 3) == ("Y", 1, 2, 3) and m.fn is fn
    assert m.p0.dtype == float and m.p0.tolist() == [1.0, 2.0]
    assert not hasattr(m, "regressor_sl")
    arr = np.array([1.0, 2.0])
    m2 = ctl.FunctionRegressorModel(fn, arr, sl)
    arr[0] = 5.0
    assert m2.p0.tolist() == [1.0, 2.0]  # its own copy
    assert m2.regressor_sl is sl
    assert words(ctl.FunctionRegressorModel, 3, p0) == \
        "FunctionRegressorModel needs a callable fn(qa, va, aa), got int"
    assert words(ctl.FunctionRegressorModel, fn, p0, "f") == "FunctionRegressorModel: fn_sl must be callable, got str"
    for bad, shape in (([], (0,)), (np.eye(2), (2, 2)), (3.0, ()), ([1.0, np.nan], (2,)), ([np.inf], (1,))):
        assert words(ctl.FunctionRegressorModel, fn, bad) == \
            f"FunctionRegressorModel: p0 must be a non-empty finite vector, got shape {shape}"
