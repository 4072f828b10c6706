"""Bad input: one-line errors naming the problem."""

import pytest
from fit_synthetic import synthetic_runs

from bench.cases import load_case
from bench.errors import ParameterError
from bench.fit import Observation, build_problem, check_free, fit


def test_unknown_free_key_lists_the_allowed(tuned, truth):
    runs = synthetic_runs(truth, [13.0], seed=0)
    with pytest.raises(ParameterError, match=r"'k_b' are not parameters; allowed: m, I_P, .*k_a, d_a") as err:
        fit(tuned, runs, ["k_a", "k_b"])
    assert "\n" not in str(err.value)


@pytest.mark.parametrize(
    ("free", "match"),
    [
        ([], "no free parameter"),
        (["k_a", "k_a"], "repeated"),
        (["spin_hz"], "not parameters"),
        (["n_rods"], "not parameters"),
        (["k_a", "rod_length"], "tied by Eq. 26"),
    ],
)
def test_bad_free_sets(tuned, free, match):
    with pytest.raises(ParameterError, match=match):
        check_free(tuned, free)


def test_absorber_key_on_a_locked_case():
    with pytest.raises(ParameterError, match="locked absorber: k_a cannot be fitted"):
        check_free(load_case("mistuned"), ["k_a"])


def test_too_few_observations(tuned):
    one = Observation(
        source="notebook:a", spin_hz=13.0, semi_major={"top": 5e-4}, semi_major_se={"top": 1e-5}, m_D=0.25
    )
    with pytest.raises(ParameterError, match=r"too few observations: 1 real observable\(s\) for 2 free"):
        build_problem(tuned, [one], ["k_a", "d_a"])


def test_one_semi_major_axis_without_unbalance_says_nothing(tuned):
    one = Observation(
        source="notebook:a", spin_hz=13.0, semi_major={"top": 5e-4}, semi_major_se={"top": 1e-5}
    )
    with pytest.raises(ParameterError, match="one semi-major axis says nothing with an unknown unbalance"):
        build_problem(tuned, [one], ["k_a"])


@pytest.mark.parametrize("spin", [0.05, 45.0])
def test_spin_outside_the_model_validity(tuned, truth, spin):
    runs = synthetic_runs(truth, [13.0], seed=0)
    bad = Observation(
        source="fast.h5",
        spin_hz=spin,
        semi_major={"bottom": 1e-3, "top": 1e-3},
        semi_major_se={"bottom": 1e-5, "top": 1e-5},
    )
    with pytest.raises(
        ParameterError, match=r"run 'fast.h5': spin .* Hz is outside the model's validity \(0.1-30 Hz\)"
    ):
        fit(tuned, [*runs, bad], ["k_a"])


def test_no_runs(tuned):
    with pytest.raises(ParameterError, match="no runs"):
        fit(tuned, [], ["k_a"])


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({}, "give exactly one of complex amplitudes"),
        ({"semi_major": {"top": 1e-3}, "reduction": {"top": 0.5}}, "give exactly one"),
        ({"semi_major": {"middle": 1e-3}, "semi_major_se": {"middle": 1e-5}}, "unknown plane"),
        ({"semi_major": {"top": 1e-3}}, "semi_major_se must give a standard error"),
        (
            {"semi_major": {"top": 1e-3}, "semi_major_se": {"top": 0.0}},
            r"semi_major_se.top must be a number > 0",
        ),
        ({"semi_major": {"top": float("nan")}, "semi_major_se": {"top": 1.0}}, "finite"),
        ({"reduction": {"top": 0.5}, "reduction_se": {"top": 0.05}}, "needs a baseline"),
        ({"x": {"top": 1j}, "y": {"top": 1.0}, "x_se": {"top": 1.0}, "y_se": {"top": 1.0}}, "both planes"),
        ({"spin_hz": -1.0, "semi_major": {"top": 1e-3}, "semi_major_se": {"top": 1e-5}}, "spin_hz must be"),
        ({"m_D": 0.0, "semi_major": {"top": 1e-3}, "semi_major_se": {"top": 1e-5}}, "m_D must be"),
    ],
)
def test_bad_observations(kwargs, match):
    kwargs = {"source": "run.h5", "spin_hz": 13.0, **kwargs}
    with pytest.raises(ParameterError, match=match):
        Observation(**kwargs)
