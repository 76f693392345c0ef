"""DFA alpha: cross-checked against nolds and against series of known scaling exponent."""

from __future__ import annotations

import importlib
import importlib.util
import sys
import types

import numpy as np
import pytest

from experiments.errors import MetricInputError
from experiments.metrics.dfa import dfa, dfa_alpha, foot_hip_distance, log_spaced_window_sizes


def _nolds_measures() -> types.ModuleType:
    """nolds.measures; nolds 0.6.3's package init fails on Python 3.11 (it reads its datasets
    with importlib.resources.files on a module), so load the measures module on its own then."""
    try:
        import nolds

        return nolds
    except TypeError:
        spec = importlib.util.find_spec("nolds")
        package = types.ModuleType("nolds")
        package.__path__ = list(spec.submodule_search_locations)
        sys.modules.setdefault("nolds", package)
        return importlib.import_module("nolds.measures")


nolds = _nolds_measures()


def test_alpha_equals_nolds_on_the_same_series_and_windows():
    rng = np.random.default_rng(1)
    series = np.cumsum(rng.standard_normal(6000)) * 0.1 + rng.standard_normal(6000)
    sizes = log_spaced_window_sizes(len(series))
    expected = nolds.dfa(series, nvals=sizes, overlap=False, order=1, fit_exp="poly")
    assert dfa_alpha(series, sizes) == pytest.approx(expected, abs=1e-9)


def test_alpha_equals_nolds_on_a_periodic_gait_like_series():
    t = np.arange(12000) * 0.005
    rng = np.random.default_rng(2)
    series = 0.35 + 0.03 * np.sin(2 * np.pi * t / 1.3) + 0.002 * rng.standard_normal(len(t))
    sizes = np.array([4, 8, 16, 32, 64, 128, 256, 512, 1024])
    expected = nolds.dfa(series, nvals=sizes, overlap=False, order=1, fit_exp="poly")
    assert dfa_alpha(series, sizes) == pytest.approx(expected, abs=1e-9)


def test_white_noise_has_alpha_near_one_half():
    alphas = [dfa_alpha(np.random.default_rng(s).standard_normal(10000)) for s in range(5)]
    assert np.mean(alphas) == pytest.approx(0.5, abs=0.05)
    assert all(abs(a - 0.5) < 0.1 for a in alphas)


def test_random_walk_has_alpha_near_three_halves():
    walks = [np.cumsum(np.random.default_rng(s).standard_normal(10000)) for s in range(5)]
    alphas = [dfa_alpha(w) for w in walks]
    assert np.mean(alphas) == pytest.approx(1.5, abs=0.07)
    assert all(abs(a - 1.5) < 0.15 for a in alphas)


def test_fluctuation_of_white_noise_grows_as_square_root_of_window():
    result = dfa(np.random.default_rng(3).standard_normal(20000), [10, 1000])
    assert result.fluctuations[1] / result.fluctuations[0] == pytest.approx(10.0, rel=0.15)


def test_mean_of_window_rms_differs_little_from_pooled_rms_on_noise():
    series = np.random.default_rng(4).standard_normal(8000)
    pooled = dfa(series, aggregate="rms").alpha
    averaged = dfa(series, aggregate="mean").alpha
    assert averaged == pytest.approx(pooled, abs=0.03)


def test_default_windows_are_log_spaced_from_four_to_a_tenth_of_the_series():
    sizes = log_spaced_window_sizes(12000)
    assert sizes[0] == 4 and sizes[-1] == 1200
    ratios = sizes[1:] / sizes[:-1]
    assert np.allclose(ratios, ratios.mean(), rtol=0.2)


def test_foot_hip_distance_is_euclidean_in_the_hip_frame():
    xz = np.array([[0.3, -0.4], [0.0, -0.35]])
    assert np.allclose(foot_hip_distance(xz), [0.5, 0.35])


@pytest.mark.parametrize(
    ("series", "message"),
    [
        ([], "empty series"),
        ([1.0, np.nan] * 50, "NaN"),
        (np.ones(200), "constant or exactly linear"),
        (np.arange(30.0), "too few"),
    ],
)
def test_bad_series_is_refused_with_its_problem_named(series, message):
    with pytest.raises(MetricInputError, match=message):
        dfa_alpha(series)


def test_window_larger_than_half_the_series_is_refused():
    with pytest.raises(MetricInputError, match="window_sizes"):
        dfa_alpha(np.random.default_rng(0).standard_normal(100), [4, 80])
