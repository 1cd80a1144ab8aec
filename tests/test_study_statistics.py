"""A study's designs and statistics against closed forms (no rotor, no cluster).

References: Wilson's score interval (E. B. Wilson, J. Am. Stat. Assoc. 22, 1927;
the 5-of-10 interval 0.2366-0.7634 is the textbook example, e.g. Newcombe,
Stat. Med. 17, 1998, Table II); the Ishigami function's Sobol indices
(Ishigami and Homma 1990; closed form in Saltelli et al., "Global
Sensitivity Analysis: The Primer", 2008, and in SALib's own tests); the
indices of a linear model of independent inputs, a_i^2 var_i / sum.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import stats

from asymrotor_cli.analyses.study_design import inverse_cdf, study_design, unit_samples
from asymrotor_cli.analyses.study_statistics import (
    probability,
    probability_curve,
    sobol_indices,
    threshold_percentiles,
    wilson_interval,
)
from asymrotor_cli.rotorfile.study_file import ResolvedParameter, SampledDistribution


def _parameter(name: str, kind: str, **values: float) -> ResolvedParameter:
    return ResolvedParameter(name, (f"stations.{name}.mass",), "mass", 1.0,
                             distribution=SampledDistribution(kind, tuple(values.items())))


def test_monte_carlo_gives_each_case_its_own_stream():
    """The first cases of a larger study are those of a smaller one (per-case streams from the seed)."""
    small = unit_samples("monte-carlo", 3, 5, 42)
    large = unit_samples("monte-carlo", 3, 12, 42)
    assert np.array_equal(small, large[:5])
    assert not np.array_equal(unit_samples("monte-carlo", 3, 5, 43), small)
    assert ((0 < large) & (large < 1)).all()


def test_a_latin_hypercube_has_one_point_in_each_stratum_of_each_parameter():
    points = unit_samples("latin-hypercube", 4, 50, 7)
    for column in points.T:
        assert sorted(np.floor(column * 50).astype(int)) == list(range(50))
    assert np.array_equal(points, unit_samples("latin-hypercube", 4, 50, 7))


def test_a_sobol_design_has_n_times_d_plus_2_cases():
    assert unit_samples("sobol", 3, 64, 1).shape == (64 * 5, 3)


def test_a_grid_varies_the_first_parameter_slowest():
    a = ResolvedParameter("a", ("x",), "mass", 1.0, grid_values=(1.0, 2.0))
    b = ResolvedParameter("b", ("y",), "mass", 1.0, grid_values=(10.0, 20.0, 30.0))
    design = study_design([a, b], "grid", None, 0)
    assert design.values.tolist() == [[1, 10], [1, 20], [1, 30], [2, 10], [2, 20], [2, 30]]


@pytest.mark.parametrize("kind, values, reference", [
    ("uniform", {"low": 2.0, "high": 5.0}, stats.uniform(2.0, 3.0)),
    ("log-uniform", {"low": 1e7, "high": 1.5e8}, stats.loguniform(1e7, 1.5e8)),
    ("normal", {"mean": 5.0, "std": 0.5}, stats.norm(5.0, 0.5)),
    ("truncated-normal", {"mean": 5.0, "std": 1.0, "low": 4.5, "high": 8.0}, stats.truncnorm(-0.5, 3.0, 5.0, 1.0)),
    ("lognormal", {"median": 2.0, "sigma": 0.3}, stats.lognorm(0.3, scale=2.0)),
])
def test_inverse_cdfs_are_scipys(kind, values, reference):
    u = np.linspace(0.01, 0.99, 25)
    found = inverse_cdf(SampledDistribution(kind, tuple(values.items())), u)
    np.testing.assert_allclose(found, reference.ppf(u), rtol=1e-12)
    # and a large Monte Carlo sample has the distribution's mean (to 4 standard errors)
    sample = study_design([_parameter("p", kind, **values)], "monte-carlo", 4000, 3).values[:, 0]
    assert abs(sample.mean() - reference.mean()) < 4 * reference.std() / math.sqrt(sample.size)
    if kind == "truncated-normal":
        assert sample.min() >= 4.5 and sample.max() <= 8.0


def test_wilson_intervals_match_the_closed_forms():
    low, high = wilson_interval(5, 10)
    assert (round(low, 4), round(high, 4)) == (0.2366, 0.7634)
    z = stats.norm.ppf(0.975)
    assert wilson_interval(0, 12) == (0.0, pytest.approx(z * z / (12 + z * z), rel=1e-12))
    assert wilson_interval(12, 12) == (pytest.approx(12 / (12 + z * z), rel=1e-12), 1.0)


def test_failed_cases_enter_no_estimate_but_the_worst_case():
    found = probability([True, False, None, True, False])
    assert (found.hits, found.decided, found.failed) == (2, 4, 1)
    assert found.estimate == 0.5
    assert found.worst == pytest.approx(3 / 5)
    assert (found.low, found.high) == wilson_interval(2, 4)


def test_threshold_percentiles_count_stable_cases_above_the_range():
    # inverted CDF: the p-th percentile of n values is the ceil(p n / 100)-th smallest
    values = [3000.0, 1000.0, None, 2000.0]
    assert threshold_percentiles(values, (25, 50, 75, 90)) == (1000.0, 2000.0, 3000.0, None)


def test_the_probability_curve_counts_the_cases_unstable_at_each_speed():
    ranges = [[(1.0, 2.0, True, True)], [(1.5, 3.0, True, True)], []]
    estimate, low, high = probability_curve(ranges, np.array([0.5, 1.2, 1.7, 2.5]))
    assert estimate.tolist() == pytest.approx([0, 1 / 3, 2 / 3, 1 / 3])
    assert (low <= estimate).all() and (estimate <= high).all()


def _sobol(parameters, function, base=1024, seed=11):
    design = study_design(parameters, "sobol", base, seed)
    outputs = function(design.values)
    return sobol_indices("y", design.names, outputs, base, seed)


def test_sobol_indices_of_the_ishigami_function_are_recovered():
    a, b = 7.0, 0.1
    parameters = [_parameter(f"x{k}", "uniform", low=-math.pi, high=math.pi) for k in (1, 2, 3)]
    found = _sobol(parameters, lambda x: np.sin(x[:, 0]) + a * np.sin(x[:, 1]) ** 2
                   + b * x[:, 2] ** 4 * np.sin(x[:, 0]), base=4096)
    v = a * a / 8 + b * math.pi**4 / 5 + b * b * math.pi**8 / 18 + 0.5
    v1 = 0.5 * (1 + b * math.pi**4 / 5) ** 2
    v2 = a * a / 8
    v13 = b * b * math.pi**8 * (1 / 18 - 1 / 50)
    first = (v1 / v, v2 / v, 0.0)
    total = ((v1 + v13) / v, v2 / v, v13 / v)
    for k in range(3):
        # within twice SALib's 95 % half-width (or 0.02 absolute), and that half-width below 0.05
        assert abs(found.first[k] - first[k]) < max(2 * found.first_conf[k], 0.02), (k, found.first, first)
        assert abs(found.total[k] - total[k]) < max(2 * found.total_conf[k], 0.02), (k, found.total, total)
        assert found.first_conf[k] < 0.05 and found.total_conf[k] < 0.05


def test_sobol_indices_of_a_linear_model_of_normal_inputs_are_its_variance_shares():
    parameters = [_parameter("x1", "normal", mean=0.0, std=1.0), _parameter("x2", "normal", mean=5.0, std=3.0)]
    found = _sobol(parameters, lambda x: 2 * x[:, 0] + x[:, 1])
    shares = (4 / 13, 9 / 13)
    for k in range(2):
        assert found.first[k] == pytest.approx(shares[k], abs=max(2 * found.first_conf[k], 0.02))
        assert found.total[k] == pytest.approx(shares[k], abs=max(2 * found.total_conf[k], 0.02))
