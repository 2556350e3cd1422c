"""Policies stepped from Python, evaluation on the C++ engine, and agreement with the CLI."""

import json
import subprocess

import numpy as np
import pytest

import ncp

MOUNTAIN_CAR = "mountaincar_gym_tw_optimized.bnn"


def python_episode(task, policy, env, seed):
    """One episode the way the C++ evaluator runs it, written out in Python."""
    obs, _ = env.reset(seed=seed)
    policy.reset()  # the policy does the task's warm-up step inside its first step()
    total = 0.0
    for _ in range(task.horizon):
        obs, reward, terminated, truncated, _ = env.step(policy.step(obs))
        total += reward
        if terminated or truncated:
            break
    return total


def test_reference_circuit_matches_the_cli(reference, cli):
    circuit = reference(MOUNTAIN_CAR)
    out = subprocess.run([cli, "run", "mountaincar-gym", "--circuit", circuit, "--episodes", "100",
                          "--json"], check=True, capture_output=True, text=True).stdout
    expected = json.loads(out)
    result = ncp.evaluate("mountaincar-gym", circuit, episodes=100, seed=1)
    assert result.mean == expected["mean"]
    assert round(result.mean, 3) == 99.285
    np.testing.assert_array_equal(result.returns, expected["returns"])
    assert result.steps == expected["steps"]
    assert result.success and result.terminated == 100


def test_policy_stepped_from_python_gives_the_same_returns(reference):
    task = ncp.load_task("mountaincar-gym")
    circuit = ncp.load_circuit(reference(MOUNTAIN_CAR))
    policy = ncp.Policy(task, circuit)
    env = ncp.make(task.environment, dtype=np.float64)  # the values the C++ evaluator sees
    seeds = ncp.episode_seeds(1, 5)
    returns = [python_episode(task, policy, env, s) for s in seeds]
    expected = ncp.evaluate(task, circuit, episodes=5, seed=1).returns
    np.testing.assert_allclose(returns, expected, rtol=0, atol=1e-9)


def test_policy_state():
    policy = ncp.Policy("mountaincar-gym")
    assert policy.neuron_names[9:] == ["FWD", "REV"]
    np.testing.assert_array_equal(policy.potentials, np.full(11, -70.0))
    action = policy.step([-0.5, 0.0])
    assert action.shape == (1,) and -1.0 <= action[0] <= 1.0
    assert not np.array_equal(policy.potentials, np.full(11, -70.0))
    policy.reset()
    np.testing.assert_array_equal(policy.potentials, np.full(11, -70.0))
    with pytest.raises(ncp.Error, match="observation: expected 2 values, got 3"):
        policy.step([0.0, 0.0, 0.0])


def test_overrides_change_the_task(reference):
    circuit = reference(MOUNTAIN_CAR)
    saturating = ncp.evaluate("mountaincar-gym", circuit, episodes=20,
                              overrides={"model.sensory_saturation": True})
    assert saturating.mean < 0  # the reference README: the saturating mapping fails
    same = ncp.evaluate("mountaincar-gym", circuit, episodes=20,
                        overrides=["model.sensory_saturation=false"])
    assert same.mean > 99
    task = ncp.load_task("mountaincar-gym", {"horizon": 50, "search.agents": 3})
    assert task.horizon == 50 and task.agents == 3
    with pytest.raises(ncp.Error, match="overrides apply while loading"):
        ncp.evaluate(task, overrides={"horizon": 10})


def test_trace_records_every_step(reference):
    tr = ncp.trace("mountaincar-gym", reference(MOUNTAIN_CAR), seed=4)
    steps = tr["steps"]
    assert tr["observations"].shape == (steps, 2)
    assert tr["actions"].shape == (steps, 1)
    assert tr["potentials"].shape == (steps, 11)
    assert tr["rewards"].sum() == pytest.approx(tr["return"])
    assert tr["terminated"]


def test_tasks_and_their_errors(tmp_path):
    assert "mountaincar-gym" in ncp.tasks()
    task = ncp.load_task("mountaincar-gym")
    assert task.environment == "MountainCarContinuous-v0" and task.warmup_step
    assert task.sensory[1] == {"observation": 1, "projected": False, "transform": "identity",
                               "positive": "ALM", "negative": "PVD", "lower": -0.02,
                               "upper": 0.02}
    assert task.projection == {"inputs": 0, "outputs": 0}
    cheetah = ncp.load_task("halfcheetah")
    assert cheetah.projection == {"inputs": 2, "outputs": 2}
    assert cheetah.sensory[0]["projected"] and not cheetah.sensory[1]["projected"]
    assert cheetah.motor[1]["projected"] and cheetah.motor[1]["action"] == 1
    assert ncp.parse_task(ncp.task_text("mountaincar-gym")).name == "mountaincar-gym"
    with pytest.raises(ncp.Error, match="task_text: no built-in task 'nope'"):
        ncp.task_text("nope")
    resolved = ncp.task_text("parking-4dof", resolved=True)
    assert "base =" not in resolved and "horizon = 320" in resolved
    assert ncp.parse_task(resolved).motor == ncp.load_task("parking-4dof").motor
    with pytest.raises(ncp.Error, match="no such task file or built-in task"):
        ncp.load_task("no-such-task")
    with pytest.raises(ncp.Error, match="unknown key 'bogus'"):
        ncp.load_task("mountaincar-gym", {"bogus": 1})
    bad = tmp_path / "bad.toml"
    bad.write_text(ncp.task_text("mountaincar-gym").replace('positive = "PLM"', 'positive = "XYZ"'))
    with pytest.raises(ncp.Error, match="the circuit has no neuron 'XYZ'"):
        ncp.evaluate(str(bad), episodes=1)


def test_evaluate_refuses_a_negative_thread_count():
    with pytest.raises(ncp.Error, match="evaluate: threads must be at least 0"):
        ncp.evaluate("mountaincar-gym", episodes=1, threads=-1)
