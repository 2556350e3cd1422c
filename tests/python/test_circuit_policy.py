"""ncp.CircuitPolicy in a loop of one's own over ncp.make: the same returns as ncp.evaluate,
with a task's mapping or one made from the spaces alone."""

import numpy as np
import pytest

import ncp


def loop_returns(env, policy, seeds):
    """A plain Gymnasium loop: reset both, act until the episode ends."""
    returns = []
    for seed in seeds:
        obs, _ = env.reset(seed=seed)
        policy.reset()
        total, done = 0.0, False
        while not done:
            obs, reward, terminated, truncated, _ = env.step(policy.act(obs))
            total, done = total + reward, terminated or truncated
        returns.append(total)
    return returns


def test_a_loop_over_make_gives_evaluates_returns():
    policy = ncp.CircuitPolicy(task="mountaincar-gym", circuit="trained")
    assert policy.warmup_step and policy.action_space.dtype == np.float32
    # float64 observations and actions: the values ncp's own rollouts see, so equal returns.
    env = ncp.make("mountaincar-gym", dtype=np.float64)
    exact = ncp.CircuitPolicy(task="mountaincar-gym", circuit="trained",
                              observation_space=env.observation_space,
                              action_space=env.action_space)
    returns = loop_returns(env, exact, ncp.episode_seeds(1, 5))
    expected = ncp.evaluate("mountaincar-gym", "trained", episodes=5, seed=1)
    assert returns == list(expected.environment_returns)
    # Gym's float32 rounds what the policy sees and does: close, not equal.
    rounded = loop_returns(ncp.make("mountaincar-gym"), policy, ncp.episode_seeds(1, 5))
    np.testing.assert_allclose(rounded, expected.environment_returns, rtol=0, atol=1e-4)


def test_parking_in_float32_is_exact():
    # The parking simulator computes in float32: its observations and actions lose nothing.
    env = ncp.make("parking")
    policy = ncp.CircuitPolicy(task="parking", circuit="trained")
    assert env.observation_space.dtype == np.float32
    obs, _ = env.reset(seed=0)
    policy.reset()
    action = policy.act(obs)
    assert action.dtype == np.float32 and action.shape == (2,)
    expected = ncp.evaluate("parking", "trained", episodes=2, seed=1).environment_returns
    assert loop_returns(env, policy, ncp.episode_seeds(1, 2)) == list(expected)


def test_the_spaces_alone_map_a_circuit_in_order():
    env = ncp.make("MountainCarContinuous-v0", dtype=np.float64)
    low, high = env.observation_space.low.tolist(), env.observation_space.high.tolist()
    mine = ncp.CircuitPolicy(ncp.tw_circuit(), env.observation_space, env.action_space)
    assert mine.neuron_names == ncp.tw_circuit().neuron_names
    # In order: the TW circuit's sensory neurons are PVD, PLM, AVM, ALM, its motor neurons
    # FWD, REV; the same mapping written as a task, over the spaces' bounds:
    text = ncp.task_text("mountaincar-gym")
    channels = (("PLM", "AVM", 1.0, "PVD", "PLM"), ("ALM", "PVD", 0.02, "AVM", "ALM"))
    for i, (positive, negative, bound, in_order, in_order_negative) in enumerate(channels):
        old = f'positive = "{positive}"\nnegative = "{negative}"\nbound = {bound}'
        assert old in text
        text = text.replace(old, f'positive = "{in_order}"\nnegative = "{in_order_negative}"\n'
                                 f'lower = {low[i]!r}\nupper = {high[i]!r}')
    task = ncp.parse_task(text)
    theirs = ncp.Policy(task, ncp.tw_circuit())
    obs, _ = env.reset(seed=5)
    mine.reset()
    for _ in range(20):
        action = mine.act(obs)
        np.testing.assert_array_equal(action, theirs.step(obs))
        obs, *_ = env.step(action)
    np.testing.assert_array_equal(mine.potentials, theirs.potentials)


def test_generated_wirings_and_unbounded_spaces():
    wiring = ncp.generate_ncp(sensory=4, inter=3, command=2, motor=2, seed=1)
    car = ncp.make("MountainCarContinuous-v0")
    policy = ncp.CircuitPolicy(wiring, car.observation_space, car.action_space)
    policy.reset()
    action = policy(car.reset(seed=1)[0])
    assert action.shape == (1,) and action.dtype == np.float32 and -1 <= action[0] <= 1
    unbounded = ncp.Box([-np.inf, 0.0], [np.inf, np.inf])  # two-sided, then one-sided: 3 neurons
    three = ncp.generate_ncp(sensory=3, inter=3, command=2, motor=1, seed=1)
    one_sided = ncp.Box([0.0], [2.0])
    policy = ncp.CircuitPolicy(three, unbounded, one_sided, bound=5.0)
    policy.reset()
    assert 0 <= policy.act([1.0, 1.0])[0] <= 2.0


def test_bad_arguments():
    car = ncp.make("MountainCarContinuous-v0")
    with pytest.raises(ValueError, match="CircuitPolicy: circuit is needed without task="):
        ncp.CircuitPolicy(observation_space=car.observation_space,
                          action_space=car.action_space)
    with pytest.raises(TypeError, match="CircuitPolicy: action_space must be a Box"):
        ncp.CircuitPolicy("tw", car.observation_space, None)
    with pytest.raises(ValueError, match="bound must be a finite number above 0"):
        ncp.CircuitPolicy("tw", car.observation_space, car.action_space, bound=0)
    pendulum = ncp.make("RoboschoolInvertedPendulum-v1")  # 5 observations: 10 sensory neurons
    with pytest.raises(ncp.Error, match="sensory"):
        ncp.CircuitPolicy("tw", pendulum.observation_space, pendulum.action_space)
    policy = ncp.CircuitPolicy(task="mountaincar-gym")
    with pytest.raises(ValueError, match=r"CircuitPolicy.act: observation has shape \(3,\), "
                                         r"expected \(2,\)"):
        policy.act([0.0, 0.0, 0.0])
    with pytest.raises(ncp.Error, match="observation"):  # the task's mapping checks the spaces
        ncp.CircuitPolicy(task="mountaincar-gym", observation_space=ncp.Box([-1.0], [1.0]),
                          action_space=car.action_space)
