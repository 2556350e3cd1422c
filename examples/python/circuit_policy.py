"""A circuit as the policy of your own Gymnasium loop, with ncp.CircuitPolicy.

    PYTHONPATH=build/python /usr/bin/python3 examples/python/circuit_policy.py [FRAME.ppm]

The environment comes from gymnasium.make("ncp/parking") when gymnasium is installed, else
from ncp.make("parking"): the same environment either way. The loop's returns are exactly
ncp.evaluate's. With FRAME.ppm the last frame of the first episode is saved (render_mode
"rgb_array": an image array; PPM needs no image library).
"""

import sys

import numpy as np

import ncp

try:
    import gymnasium

    env = gymnasium.make("ncp/parking", render_mode="rgb_array")
except ImportError:
    env = ncp.make("parking", render_mode="rgb_array")
print(env, env.spec.id, "up to", env.spec.max_episode_steps, "steps at",
      env.metadata["render_fps"], "frames per second;", env.observation_space)

policy = ncp.CircuitPolicy(task="parking", circuit="trained")  # the task's mapping
returns = []
for seed in ncp.episode_seeds(1, 2):  # the seeds of `ncp run parking --seed 1 --episodes 2`
    obs, info = env.reset(seed=seed)
    policy.reset()  # every episode: neurons at rest; the first act() does the warm-up step
    total, terminated, truncated = 0.0, False, False
    while not (terminated or truncated):
        obs, reward, terminated, truncated, info = env.step(policy.act(obs))
        total += reward
    returns.append(total)
    if len(returns) == 1 and len(sys.argv) > 1:
        frame = env.render()
        with open(sys.argv[1], "wb") as f:
            f.write(b"P6 %d %d 255\n" % (frame.shape[1], frame.shape[0]) + frame.tobytes())
        print(f"saved a {frame.shape[1]}x{frame.shape[0]} frame to {sys.argv[1]}")
env.close()

expected = ncp.evaluate("parking", "trained", episodes=2, seed=1).environment_returns
print(f"returns {np.round(returns, 4).tolist()}; ncp.evaluate: {np.round(expected, 4).tolist()}; "
      f"equal: {returns == list(expected)}")

# Without a task: the spaces alone map a circuit in order onto its sensory and motor neurons.
car = ncp.make("MountainCarContinuous-v0")
generated = ncp.generate_ncp(sensory=4, inter=3, command=2, motor=2, seed=1)
policy = ncp.CircuitPolicy(generated, car.observation_space, car.action_space)
obs, _ = car.reset(seed=1)
policy.reset()
print(f"a generated wiring on the spaces alone: action {policy.act(obs)} "
      f"({policy.act(obs).dtype}, as the action space)")
