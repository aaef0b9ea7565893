"""Fast tests of parallel_dyn.validate (mutation testing: pyproject.toml [tool.mutmut]). Each checks the
documented behaviour of `vector`: a finite float vector of the given length, or an InputError naming the
argument, the expected length and the offending shape / indices / values."""
import numpy as np
import pytest

from parallel_dyn import InputError
from parallel_dyn.validate import vector


def test_a_good_vector_comes_back_as_floats():
    a = vector([1, 2, 3], 3, "q")
    assert a.dtype == np.float64 and a.shape == (3,)
    assert a.tolist() == [1.0, 2.0, 3.0]
    counts = np.array([100, -100], dtype=np.int8)  # integers are read as floats, not wrapped
    assert (vector(counts, 2, "q") * 1000).tolist() == [100000.0, -100000.0]
    assert vector(np.zeros(1), 1, "x").tolist() == [0.0]


@pytest.mark.parametrize("x,size,words", [
    ([1.0, 2.0], 3, "q: expected a vector of length 3, got shape (2,)"),
    ([1.0, 2.0, 3.0, 4.0], 3, "q: expected a vector of length 3, got shape (4,)"),
    ([[1.0, 2.0, 3.0]], 3, "q: expected a vector of length 3, got shape (1, 3)"),
    ([[1.0], [2.0], [3.0]], 3, "q: expected a vector of length 3, got shape (3, 1)"),  # right length, not 1-D
    (5.0, 1, "q: expected a vector of length 1, got shape ()"),
])
def test_wrong_shape_names_the_argument_and_the_shape(x, size, words):
    with pytest.raises(InputError) as e:
        vector(x, size, "q")
    assert str(e.value) == words


@pytest.mark.parametrize("x,words", [
    ([1.0, np.nan, np.inf], "tau: non-finite value(s) at index [1, 2]: [nan, inf]"),
    ([-np.inf, 0.0, 0.0], "tau: non-finite value(s) at index [0]: [-inf]"),
    ([0.0, 0.0, np.nan], "tau: non-finite value(s) at index [2]: [nan]"),
])
def test_non_finite_values_are_named_by_index_and_value(x, words):
    with pytest.raises(InputError) as e:
        vector(x, 3, "tau")
    assert str(e.value) == words
