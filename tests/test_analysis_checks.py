"""The input checks every analysis shares (reduced2d.analysis._validation): what each accepts,
what it returns, and the one-line refusal naming the parameter."""
import numpy as np
import pytest

from reduced2d.analysis import _validation as check


def test_points_gain_a_frame_axis_and_refusals_name_the_parameter_and_shape():
    one = check.frames_of_points([[0, 1], [2, 3]], "pos")
    assert one.shape == (1, 2, 2) and one.dtype == float
    assert check.frames_of_points(np.zeros((3, 1, 2)), "pos").shape == (3, 1, 2)
    for bad, words in ((np.zeros((2, 3)), r"^pos must have shape \(frames, N, 2\) or \(N, 2\) with N >= 1, got \(2, 3\)$"),
                       (np.zeros((0, 2, 2)), r"got \(0, 2, 2\)$"), (np.zeros((2, 0, 2)), r"got \(2, 0, 2\)$"),
                       (np.zeros(4), r"got \(4,\)$"),
                       (np.array([[0.0, np.inf]]), r"^pos must be finite \(no NaN or inf\)$"),
                       ([["a", "b"]], r"^pos must be a numeric array, got list$"),
                       (object(), r"^pos must be a numeric array, got object$")):
        with pytest.raises(ValueError, match=words):
            check.frames_of_points(bad, "pos")


def test_vectors_and_angles_must_match_the_positions():
    v = check.matching_vectors(np.ones((4, 2)), (1, 4, 2), "vel")
    assert v.shape == (1, 4, 2)
    assert check.matching_angles(np.zeros(4), (1, 4)).shape == (1, 4)
    assert check.matching_angles(np.zeros((2, 4)), (2, 4)).shape == (2, 4)
    with pytest.raises(ValueError, match=r"^vel must have shape \(1, 4, 2\) \(as the positions\), got \(3, 2\)$"):
        check.matching_vectors(np.ones((3, 2)), (1, 4, 2), "vel")
    with pytest.raises(ValueError, match=r"^theta must have shape \(2, 4\) \(frames, N as the positions\), got \(4,\)$"):
        check.matching_angles(np.zeros(4), (2, 4))
    with pytest.raises(ValueError, match=r"^phi must be finite"):
        check.matching_angles([np.nan], (1, 1), "phi")


def test_numbers_above_zero_or_a_minimum():
    assert check.positive("2.5", "x") == 2.5 and check.positive(1e-300, "x") > 0
    assert check.positive(3.0, "x", minimum=3.0) == 3.0
    for bad, minimum, words in ((0.0, 0.0, r"^x must be a finite number > 0, got 0.0$"),
                                (2.9, 3.0, r"^x must be a finite number >= 3.0, got 2.9$"),
                                (float("inf"), 0.0, r"> 0, got inf$"), ("a", 0.0, r"got 'a'$"),
                                (None, 0.0, r"got None$")):
        with pytest.raises(ValueError, match=words):
            check.positive(bad, "x", minimum)
    assert check.positive_int(2.0, "k") == 2 and isinstance(check.positive_int(2.0, "k"), int)
    assert check.positive_int(5, "k", minimum=5) == 5
    for bad, words in ((0, r"^k must be an integer >= 1, got 0$"), (1.5, r"got 1.5$"), (True, r"got True$"),
                       ("2", r"got '2'$"), (None, r"got None$")):
        with pytest.raises(ValueError, match=words):
            check.positive_int(bad, "k")


def test_a_point_and_increasing_edges():
    np.testing.assert_array_equal(check.point((1, -2), "center"), [1.0, -2.0])
    for bad in ((1, 2, 3), (np.nan, 0.0), "ab"):
        with pytest.raises(ValueError, match=r"^center must be"):
            check.point(bad, "center")
    np.testing.assert_array_equal(check.increasing_edges([0, 0.5, 1], "edges", 0.0, 1.0), [0.0, 0.5, 1.0])
    for bad in ([0.5], [0.0, 0.0, 1.0], [1.0, 0.5], [-0.1, 0.5], [0.5, 1.1], [[0.0, 1.0]]):
        with pytest.raises(ValueError, match=r"^edges must be >= 2 strictly increasing values in \[0.0, 1.0\]"):
            check.increasing_edges(bad, "edges", 0.0, 1.0)


def test_a_result_is_read_only_after_compute():
    class Thing(check.Computable):
        def compute(self):
            self._result = type("R", (), {"value": 3})()
            return self
    with pytest.raises(RuntimeError, match=r"^Thing.compute\(\) has not been called$"):
        Thing()._get("value")
    assert Thing().compute()._get("value") == 3
