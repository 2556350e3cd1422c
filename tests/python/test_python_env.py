"""Environments written in Python, run by the C++ evaluator and trainer."""

import numpy as np
import pytest

import ncp


def test_a_python_environment_is_evaluated(pendulum, pendulum_task):
    result = ncp.evaluate(pendulum_task, episodes=6, seed=2, env=pendulum)
    assert result.steps == [100] * 6  # the task's horizon; this pendulum never ends by itself
    assert result.terminated == 0
    # The same episodes stepped by hand give the same returns.
    task = ncp.load_task(pendulum_task)
    policy, env = ncp.Policy(task, env=pendulum), pendulum()
    for seed, expected in zip(ncp.episode_seeds(2, 6), result.returns):
        obs, _ = env.reset(seed=seed)
        policy.reset()  # its first step() also runs the task's warm-up step
        total = 0.0
        for _ in range(task.horizon):
            obs, reward, *_ = env.step(policy.step(obs))
            total += reward
        assert total == pytest.approx(expected, abs=1e-9)


def test_the_numpy_pendulum_trains_and_improves(pendulum, pendulum_task):
    before = ncp.evaluate(pendulum_task, "tw", episodes=20, seed=7, env=pendulum)
    reports = []
    result = ncp.train(pendulum_task, agents=2, iterations=100, seed=2, env=pendulum,
                       progress=reports.append)
    after = ncp.evaluate(pendulum_task, result.best_circuit, episodes=20, seed=7, env=pendulum)
    # Measured: 26.1 before, 40.5 after (100 is the most: upright for all 100 steps).
    assert after.mean > before.mean + 10
    assert not result.interrupted and len(result.agents) == 2
    assert all(a.iterations == 100 and a.environment_steps > 0 for a in result.agents)
    assert {r.agent for r in reports} == {0, 1}
    assert max(r.iteration for r in reports) == 100
    # Random search never lowers the objective except when it re-estimates it.
    final = {r.agent: r for r in reports if r.iteration == 100}
    first = {r.agent: r for r in reports if r.iteration == 0}
    assert any(final[a].objective > first[a].objective for a in (0, 1))


def test_training_on_python_environments_does_not_depend_on_threads(pendulum, pendulum_task):
    one = ncp.train(pendulum_task, agents=2, iterations=3, seed=9, env=pendulum, threads=1)
    two = ncp.train(pendulum_task, agents=2, iterations=3, seed=9, env=pendulum, threads=2)
    for a, b in zip(one.agents, two.agents):
        np.testing.assert_array_equal(a.circuit.parameters, b.circuit.parameters)


class Raising:
    def __init__(self):
        self.observation_space = ncp.Box([-1.0, -1.0], [1.0, 1.0])
        self.action_space = ncp.Box([-1.0], [1.0])

    def reset(self, seed=None, options=None):
        return np.zeros(2), {}

    def step(self, action):
        raise RuntimeError("the simulator broke")


class WrongSize(Raising):
    def reset(self, seed=None, options=None):
        return np.zeros(3), {}


class NoSpaces:
    def reset(self, seed=None):
        return np.zeros(2)

    def step(self, action):
        return np.zeros(2), 0.0, False, False, {}


def test_python_exceptions_come_back_unchanged(pendulum_task):
    with pytest.raises(RuntimeError, match="the simulator broke"):
        ncp.evaluate(pendulum_task, episodes=4, env=Raising)
    with pytest.raises(RuntimeError, match="the simulator broke"):
        ncp.train(pendulum_task, agents=2, iterations=3, env=Raising, threads=2)


def test_malformed_python_environments_raise_ncp_errors(pendulum, pendulum_task):
    with pytest.raises(ncp.Error, match="Python environment WrongSize: observation from "
                                        "reset\\(\\): expected 2 values, got 3"):
        ncp.evaluate(pendulum_task, episodes=1, env=WrongSize)
    with pytest.raises(ncp.Error, match="Python environment NoSpaces: has no observation_space"):
        ncp.evaluate(pendulum_task, episodes=1, env=NoSpaces)
    with pytest.raises(ncp.Error, match="not an instance"):
        ncp.evaluate(pendulum_task, episodes=1, env=pendulum())
    with pytest.raises(ncp.Error, match="expected a class or function"):
        ncp.train(pendulum_task, iterations=1, env=42)


class Shaped(Raising):
    """Returns observations of `shape` (holding 2 values) and rewards `reward`."""

    shape, reward = (2,), 0.0

    def reset(self, seed=None, options=None):
        return np.zeros(self.shape), {}

    def step(self, action):
        return np.zeros(self.shape), self.reward, False, False, {}


def shaped(shape=(2,), reward=0.0):
    return type("Shaped", (Shaped,), {"shape": shape, "reward": reward})


def test_wrongly_shaped_observations_are_refused(pendulum_task):
    # A (2, 1) or (1, 2, 1) array holds 2 values but is no vector; it used to be flattened.
    for shape in [(2, 1), (1, 2, 1), (1, 2)]:
        with pytest.raises(ncp.Error, match=r"observation from reset\(\): expected a flat vector "
                                            r"of numbers, got an array of shape"):
            ncp.evaluate(pendulum_task, episodes=1, env=shaped(shape))
    assert ncp.evaluate(pendulum_task, episodes=1, env=shaped((2,))).steps == [100]


def test_non_finite_rewards_are_refused(pendulum_task):
    for reward in [float("nan"), float("inf"), -float("inf")]:
        with pytest.raises(ncp.Error, match=r"Python environment Shaped: step\(\) returned the "
                                            r"reward -?(nan|inf), not a finite number"):
            ncp.evaluate(pendulum_task, episodes=2, env=shaped(reward=reward))
        with pytest.raises(ncp.Error, match="not a finite number"):
            ncp.train(pendulum_task, agents=1, iterations=1, env=shaped(reward=reward))


class MatrixActions(Raising):
    """A 2-D action space, as gymnasium's Box(shape=(1, 1)) would give."""

    def __init__(self):
        super().__init__()
        self.action_space = type("Box2D", (), {"low": -np.ones((1, 1)), "high": np.ones((1, 1))})()


def test_two_dimensional_spaces_are_refused(pendulum_task):
    with pytest.raises(ncp.Error, match=r"action_space.low: expected a flat vector of numbers, got "
                                        r"an array of shape \(1, 1\)"):
        ncp.evaluate(pendulum_task, episodes=1, env=MatrixActions)
    with pytest.raises(ValueError, match=r"Box: low has shape \(2, 2\)"):
        ncp.Box(np.zeros((2, 2)), np.ones((2, 2)))
    with pytest.raises(ValueError, match="flat vectors"):
        ncp.Box(0.0, 1.0, shape=(2, 2))


def test_a_bad_time_limit_is_an_ncp_error(pendulum, pendulum_task):
    for limit in ["x", 2.5, -1, True, [3]]:
        env = type("Limited", (pendulum,), {"time_limit": limit})
        with pytest.raises(ncp.Error, match="Python environment Limited: time_limit must be a "
                                            "whole number of steps"):
            ncp.evaluate(pendulum_task, episodes=1, env=env)
    env = type("Limited", (pendulum,), {"time_limit": np.int64(5)})
    assert ncp.evaluate(pendulum_task, episodes=1, env=env).steps == [100]  # information only
