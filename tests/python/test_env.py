"""Built-in environments with the Gymnasium conventions, and the Box class."""

import numpy as np
import pytest

import ncp

NAMES = [name for name, _ in ncp.environments()]


def test_every_environment_is_listed():
    assert "MountainCarContinuous-v0" in NAMES
    assert all(description for _, description in ncp.environments())


@pytest.mark.parametrize("name", NAMES)
def test_gymnasium_conventions(name):
    env = ncp.make(name)
    assert env.name == name and env.unwrapped is env
    obs_space, act_space = env.observation_space, env.action_space
    assert isinstance(obs_space, ncp.Box) and isinstance(act_space, ncp.Box)
    assert obs_space.low.dtype == np.float64 and np.all(obs_space.low <= obs_space.high)
    obs, info = env.reset(seed=3)
    assert isinstance(info, dict)
    assert obs.shape == obs_space.shape and obs.dtype == np.float64
    action = (act_space.low + act_space.high) / 2
    action[~np.isfinite(action)] = 0.0
    result = env.step(action)
    assert len(result) == 5
    obs2, reward, terminated, truncated, info = result
    assert obs2.shape == obs_space.shape
    assert isinstance(reward, float) and isinstance(terminated, bool) and isinstance(truncated, bool)
    assert isinstance(info, dict)
    # The same seed gives the same start.
    np.testing.assert_array_equal(env.reset(seed=3)[0], obs)


def test_episode_runs_to_the_time_limit():
    env = ncp.make("MountainCarContinuous-v0")
    assert env.time_limit == 999
    env.reset(seed=1)
    steps, truncated = 0, False
    while not truncated:
        _, _, terminated, truncated, _ = env.step([0.0])
        steps += 1
        assert not terminated  # no push, no goal
    assert steps == 999
    with pytest.raises(ncp.Error, match="call reset"):
        env.step([0.0])


def test_reset_without_seed_is_a_deterministic_sequence():
    a, b = ncp.make("MountainCarContinuous-v0"), ncp.make("MountainCarContinuous-v0")
    first = [a.reset(seed=10)[0]] + [a.reset()[0] for _ in range(3)]
    second = [b.reset(seed=10)[0]] + [b.reset()[0] for _ in range(3)]
    np.testing.assert_array_equal(first, second)
    assert len({tuple(o) for o in first}) == 4


def test_bad_input_raises_ncp_error():
    with pytest.raises(ncp.Error, match="unknown environment 'Nope-v0'"):
        ncp.make("Nope-v0")
    env = ncp.make("MountainCarContinuous-v0")
    with pytest.raises(ncp.Error, match="call reset"):
        env.step([0.0])
    env.reset(seed=0)
    with pytest.raises(ncp.Error, match="action: expected 1 values, got 2"):
        env.step([0.0, 1.0])
    with pytest.raises(ncp.Error, match="not a finite number"):
        env.step([np.inf])


def test_box():
    box = ncp.Box([-1.0, -np.inf], [1.0, np.inf])
    assert box.shape == (2,)
    assert box.contains([0.5, 100.0]) and [0.5, 1e9] in box
    assert not box.contains([2.0, 0.0]) and not box.contains([0.0])
    rng = np.random.default_rng(0)
    assert all(box.contains(box.sample(rng)) for _ in range(20))
    assert ncp.Box(-2.0, 2.0, shape=(3,)) == ncp.Box([-2.0] * 3, [2.0] * 3)
    with pytest.raises(ValueError):
        ncp.Box([1.0], [0.0])
