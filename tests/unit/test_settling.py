"""The core's one settling rule, on sequences whose settling is known in closed form."""

import numpy as np

from enginelab.core.settling import change_ratio, settled, settled_from


def test_a_geometric_approach_settles_where_its_step_falls_below_the_tolerance():
    """x_k = 1 + 2^-k: two samples k, k+1 differ by 2^-(k+1), relative to 1 + 2^-(k+1); that is
    below 1e-3 first for k + 1 = 10 (2^-10 = 9.8e-4), so the run has settled from sample 9."""
    x = 1.0 + 0.5 ** np.arange(30)
    assert settled_from({"x": x}, 1e-3, 2) == 9
    # a wider window needs its whole span inside: 2^-k - 2^-(k+2) = 0.75·2^-k < 1e-3 first at k = 10
    assert settled_from({"x": x}, 1e-3, 3) == 10
    # every signal must settle: a second one that settles later decides
    assert settled_from({"x": x, "y": 1.0 + 0.9 ** np.arange(30)}, 1e-3, 2) is None
    # y_k = 1 + 0.7^k: 0.3·0.7^k < 1e-3 (1 + 0.7^(k+1)) first at k = 16 (9.97e-4)
    assert settled_from({"x": x, "y": 1.0 + 0.7 ** np.arange(30)}, 1e-3, 2) == 16


def test_a_fixed_scale_a_non_finite_sample_and_an_unsettled_end():
    ripple = np.array([0.0, 2e-3, -2e-3, 1e-4, -1e-4, 1e-4])
    # about zero, the spread is judged against a stated size (a stroke), not the value's own
    assert float(change_ratio({"x": ripple[-3:]}, {"x": 1.0})["x"]) == np.float64(2e-4)
    assert settled_from({"x": ripple}, 1e-3, 3, {"x": 1.0}) == 3
    assert settled_from({"x": np.array([1.0, 1.0, np.nan, 1.0, 1.0])}, 1e-3, 2) == 3
    assert settled_from({"x": np.array([1.0, 1.0, 1.0, 2.0])}, 1e-3, 2) is None
    assert not bool(settled({"x": np.array([1.0, np.inf])}, 1e-3))
