"""Built-in environments with Gymnasium's API (without gymnasium: test_gymnasium.py has the
path with it), one naming for tasks and environments, rendering, and the Box class."""

import importlib.util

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
    assert env.name == name and env.unwrapped is env and env.task is None
    obs_space, act_space = env.observation_space, env.action_space
    assert isinstance(obs_space, ncp.Box) and isinstance(act_space, ncp.Box)
    # The original environment's dtypes (float32 for Gym's; docs/python.md lists them).
    obs_dtype, act_dtype = ncp.DTYPES[name]
    assert obs_space.dtype == obs_dtype and act_space.dtype == act_dtype
    assert obs_space.low.dtype == obs_dtype and np.all(obs_space.low <= obs_space.high)
    obs, info = env.reset(seed=3)
    assert isinstance(info, dict)
    assert obs.shape == obs_space.shape and obs.dtype == obs_dtype and obs in obs_space
    assert env.spec.id == "ncp/" + name
    assert env.spec.max_episode_steps == (env.time_limit or None)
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
    with pytest.raises(ncp.Error, match="unknown environment 'Nope-v0': neither a task"):
        ncp.make("Nope-v0")
    with pytest.raises(TypeError, match="make: name must be"):
        ncp.make(3)
    with pytest.raises(ValueError, match="dtype: expected None"):
        ncp.make("mountaincar-gym", dtype=np.int32)
    with pytest.raises(ValueError, match="render_mode: expected None, 'human' or 'rgb_array'"):
        ncp.make("mountaincar-gym", render_mode="ansi")
    with pytest.raises(ValueError, match="width: expected a whole number of pixels"):
        ncp.make("parking", render_mode="rgb_array", width=0)
    with pytest.raises(ncp.Error, match="overrides apply to tasks"):
        ncp.make("MountainCarContinuous-v0", overrides={"horizon": 5})
    with pytest.raises(ncp.Error, match="seed must be a whole number"):
        ncp.make("mountaincar-gym").reset(seed=-1)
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
    # As gymnasium's Box: samples of its dtype, and an array of a wider dtype is not in it.
    single = ncp.Box([-1.0], [1.0], dtype=np.float32)
    assert single.sample(rng).dtype == np.float32 and single.low.dtype == np.float32
    assert np.zeros(1, np.float32) in single and np.zeros(1, np.float64) not in single
    assert [0.5] in single


def test_tasks_and_environments_share_one_naming(tmp_path):
    by_task = ncp.make("mountaincar-gym")
    assert by_task.name == "MountainCarContinuous-v0" and by_task.task.name == "mountaincar-gym"
    assert by_task.spec.id == "ncp/mountaincar-gym"
    assert by_task.spec.max_episode_steps == 999  # the environment's limit, before the horizon
    for same in ("ncp/mountaincar-gym", ncp.load_task("mountaincar-gym")):
        np.testing.assert_array_equal(ncp.make(same).reset(seed=4)[0], by_task.reset(seed=4)[0])
    assert ncp.make("ncp/Parking").name == "Parking"
    path = tmp_path / "mine.toml"
    path.write_text(ncp.task_text("mountaincar-gym"))
    assert ncp.make(str(path)).task.name == "mountaincar-gym"
    # A task's horizon truncates its episodes, as the evaluator ends them.
    short = ncp.make("mountaincar-gym", overrides={"horizon": 50})
    assert short.spec.max_episode_steps == 50
    short.reset(seed=1)
    for step in range(1, 51):
        _, _, terminated, truncated, _ = short.step([0.0])
        assert not terminated and truncated == (step == 50)
    with pytest.raises(ncp.Error, match="call reset"):
        short.step([0.0])
    assert ncp.make("parking").spec.max_episode_steps == 320  # no limit of its own


def test_float64_gives_the_values_of_ncps_rollouts():
    exact, rounded = ncp.make("mountaincar-gym", dtype=np.float64), ncp.make("mountaincar-gym")
    assert exact.observation_space.dtype == np.float64 and exact.action_space.dtype == np.float64
    a, b = exact.reset(seed=2)[0], rounded.reset(seed=2)[0]
    assert a.dtype == np.float64 and b.dtype == np.float32
    np.testing.assert_array_equal(a.astype(np.float32), b)
    assert exact.spec.kwargs == {"name": "mountaincar-gym", "dtype": np.float64}


def test_gymnasium_attributes():
    env = ncp.make("MountainCarContinuous-v0")
    assert env.metadata["render_modes"] == ["human", "rgb_array"]
    assert env.metadata["render_fps"] == 30 and env.render_mode is None
    env.reset(seed=3)
    assert env.np_random_seed == 3
    assert env.np_random.random() == np.random.default_rng(3).random()
    env.reset()  # no seed: the generator goes on
    assert env.np_random_seed == 3
    env.np_random = np.random.default_rng(9)
    assert env.np_random_seed == -1
    assert ncp.make("HalfCheetah-v5").metadata["render_fps"] == 20
    with ncp.make("parking") as env:
        assert repr(env) == "<ncp.Env parking (Parking)>"


@pytest.mark.parametrize("name", NAMES)
def test_render_draws_the_current_state(name):
    env = ncp.make(name, render_mode="rgb_array")
    assert env.render() is None  # nothing to draw before reset
    obs, _ = env.reset(seed=1)
    first = env.render()
    assert first.shape == (400, 600, 3) and first.dtype == np.uint8
    assert len(np.unique(first.reshape(-1, 3), axis=0)) >= 3  # more than a blank canvas
    action = np.clip(np.ones(env.action_space.shape), env.action_space.low,
                     env.action_space.high).astype(env.action_space.dtype)
    for _ in range(30):
        _, _, terminated, truncated, _ = env.step(action)
        if terminated or truncated:
            break
    assert not np.array_equal(env.render(), first)  # the scene moved
    small = ncp.make(name, render_mode="rgb_array", width=120, height=80)
    small.reset(seed=1)
    assert small.render().shape == (80, 120, 3)


def test_render_modes_that_cannot_draw():
    env = ncp.make("parking")
    env.reset(seed=0)
    with pytest.warns(UserWarning, match="render_mode"):
        assert env.render() is None
    if importlib.util.find_spec("pygame") is None:
        with pytest.raises(ncp.Error, match="render_mode='human' needs pygame"):
            ncp.make("parking", render_mode="human")
