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
        policy.reset()
        policy.step(obs)  # the task's warm-up step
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
