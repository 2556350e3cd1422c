"""ncp.evaluate_population: a population's objective estimates, each the candidate's own
(the episodes ncp.evaluate runs with population_seed), whatever the threads; bad rows named."""

import numpy as np
import pytest

import ncp

TASK = {"horizon": 150, "objective.rollouts": 6, "objective.filter": 3}


def population(circuit, rows, seed):
    """Perturbations of the circuit's parameters within their bounds."""
    low, high = circuit.parameter_bounds
    rng = np.random.default_rng(seed)
    noise = 0.2 * (high - low) * (rng.random((rows, low.size)) - 0.5)
    return np.clip(circuit.parameters + noise, low, high)


def worst_mean(returns, k):
    """The trainer's estimate, summed in the same order as the C++ code."""
    worst = sorted(returns)[:k]
    return sum(worst) / len(worst)


@pytest.fixture(scope="module")
def task():
    return ncp.load_task("invpend-roboschool", TASK)


def test_every_estimate_is_the_candidates_own(task):
    circuit = ncp.population_circuit(task)
    thetas = population(circuit, 4, 1)
    objectives = ncp.evaluate_population(task, thetas, seed=9)
    assert objectives.shape == (4,) and objectives.dtype == np.float64
    for i, theta in enumerate(thetas):
        candidate = ncp.population_circuit(task)
        candidate.parameters = theta
        returns = ncp.evaluate(task, candidate, episodes=6, seed=ncp.population_seed(9, i)).returns
        assert objectives[i] == worst_mean(returns, 3), i
    assert len(set(objectives)) > 1
    common = ncp.evaluate_population(task, thetas, seed=9, episodes=4, common_seeds=True)
    candidate.parameters = thetas[0]
    assert common[0] == worst_mean(ncp.evaluate(task, candidate, episodes=4, seed=9).returns, 3)


def test_estimates_do_not_depend_on_the_threads(task):
    thetas = population(ncp.population_circuit(task), 5, 2)
    all_cores = ncp.evaluate_population(task, thetas, seed=4)
    for threads in (1, 2):
        np.testing.assert_array_equal(
            ncp.evaluate_population(task, thetas, seed=4, threads=threads), all_cores)
    np.testing.assert_array_equal(  # a list of lists, and the task by name
        ncp.evaluate_population("invpend-roboschool", thetas.tolist(), seed=4, overrides=TASK),
        all_cores)
    assert ncp.evaluate_population(task, np.empty((0, thetas.shape[1]))).shape == (0,)


def test_a_task_projection_adds_its_columns():
    cheetah = ncp.load_task("halfcheetah", {"horizon": 5, "objective.rollouts": 2,
                                            "objective.filter": 1})
    structure = ncp.population_circuit(cheetah)
    assert structure.parameters.size == ncp.tw_circuit().parameters.size + 17 * 2 + 2 * 6
    assert ncp.evaluate_population(cheetah, structure.parameters[None, :]).shape == (1,)


def test_bad_input_names_the_argument_row_and_column(task):
    thetas = population(ncp.population_circuit(task), 3, 3)
    columns = thetas.shape[1]
    with pytest.raises(ncp.Error, match=rf"thetas has shape \({columns},\), expected "
                                        rf"\(P, {columns}\).*v\[None, :\]"):
        ncp.evaluate_population(task, thetas[0])
    with pytest.raises(ncp.Error, match=rf"thetas has shape \(3, 5\), expected \(P, {columns}\)"):
        ncp.evaluate_population(task, thetas[:, :5])
    with pytest.raises(ncp.Error, match="thetas: expected a 2-D array of numbers"):
        ncp.evaluate_population(task, "not numbers")
    bad = thetas.copy()
    bad[1, columns - 1] = np.nan
    with pytest.raises(ncp.Error, match=rf"thetas: row 1, column {columns - 1} \(cm of neuron "
                                        r"\w+\) is nan, not a finite number"):
        ncp.evaluate_population(task, bad)
    bad = thetas.copy()
    bad[2, 0] = 4.0
    with pytest.raises(ncp.Error, match=r"row 2, column 0 \(w of synapse \w+ -> \w+\) is 4, "
                                        r"outside its bounds \[0, 3\]"):
        ncp.evaluate_population(task, bad)
    for name, kwargs in (("episodes", {"episodes": 0}), ("seed", {"seed": -1}),
                         ("threads", {"threads": -2}), ("episodes", {"episodes": 2.5})):
        with pytest.raises(ncp.Error, match=f"evaluate_population: {name} must be a whole"):
            ncp.evaluate_population(task, thetas, **kwargs)
