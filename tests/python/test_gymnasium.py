"""ncp with gymnasium importable: its environments are gymnasium.Env subclasses with
gymnasium's spaces, registered as ncp/NAME. gymnasium is not installed here (and PyPI is not
reachable), so a stand-in with gymnasium's contract (Farama-Foundation/Gymnasium: core.py
Env and Wrapper, spaces.Box, envs/registration.py register, make, spec, registry, EnvSpec,
TimeLimit) is put on the path of a fresh interpreter, as is a stand-in pygame for "human"
rendering. Nothing outside these subprocesses sees them."""

import importlib.util
import os
import subprocess
import sys
import textwrap

import pytest

FAKE = {
    "gymnasium/__init__.py": '''
        """A stand-in for gymnasium, for ncp's tests."""
        from gymnasium import spaces
        from gymnasium.core import Env, Wrapper
        from gymnasium.envs.registration import make, register, registry, spec
    ''',
    "gymnasium/core.py": '''
        import numpy as np


        class Env:
            metadata = {"render_modes": []}
            render_mode = None
            spec = None
            action_space = None
            observation_space = None
            _np_random = None
            _np_random_seed = None

            def step(self, action):
                raise NotImplementedError

            def reset(self, *, seed=None, options=None):
                if seed is not None:
                    self._np_random, self._np_random_seed = np.random.default_rng(seed), seed

            def render(self):
                raise NotImplementedError

            def close(self):
                pass

            @property
            def unwrapped(self):
                return self

            @property
            def np_random(self):
                if self._np_random is None:
                    self._np_random, self._np_random_seed = np.random.default_rng(), -1
                return self._np_random

            def __enter__(self):
                return self

            def __exit__(self, *args):
                self.close()
                return False


        class Wrapper(Env):
            def __init__(self, env):
                self.env = env

            observation_space = property(lambda self: self.env.observation_space)
            action_space = property(lambda self: self.env.action_space)
            metadata = property(lambda self: self.env.metadata)
            render_mode = property(lambda self: self.env.render_mode)
            spec = property(lambda self: self.env.spec)
            np_random = property(lambda self: self.env.np_random)
            unwrapped = property(lambda self: self.env.unwrapped)

            def reset(self, *, seed=None, options=None):
                return self.env.reset(seed=seed, options=options)

            def step(self, action):
                return self.env.step(action)

            def render(self):
                return self.env.render()

            def close(self):
                return self.env.close()
    ''',
    "gymnasium/spaces.py": '''
        import numpy as np


        class Space:
            pass


        class Box(Space):
            def __init__(self, low, high, shape=None, dtype=np.float32, seed=None):
                self.dtype = np.dtype(dtype)
                shape = np.shape(low) if shape is None else shape
                self.low = np.broadcast_to(np.asarray(low, self.dtype), shape).copy()
                self.high = np.broadcast_to(np.asarray(high, self.dtype), shape).copy()
                self.shape = tuple(shape)

            def contains(self, x):
                if not isinstance(x, np.ndarray):
                    x = np.asarray(x, dtype=self.dtype)
                return bool(np.can_cast(x.dtype, self.dtype) and x.shape == self.shape
                            and np.all(x >= self.low) and np.all(x <= self.high))

            __contains__ = contains
    ''',
    "gymnasium/envs/__init__.py": "",
    "gymnasium/envs/registration.py": '''
        import dataclasses
        import importlib

        from gymnasium.core import Wrapper


        @dataclasses.dataclass
        class EnvSpec:
            id: str
            entry_point: object = None
            reward_threshold: float = None
            nondeterministic: bool = False
            max_episode_steps: int = None
            kwargs: dict = dataclasses.field(default_factory=dict)


        registry = {}


        def register(id, entry_point=None, max_episode_steps=None, kwargs=None, **rest):
            registry[id] = EnvSpec(id=id, entry_point=entry_point,
                                   max_episode_steps=max_episode_steps, kwargs=dict(kwargs or {}))


        def spec(env_id):
            return registry[env_id]


        class TimeLimit(Wrapper):
            def __init__(self, env, max_episode_steps):
                super().__init__(env)
                self._max, self._elapsed = max_episode_steps, 0

            def reset(self, **kwargs):
                self._elapsed = 0
                return self.env.reset(**kwargs)

            def step(self, action):
                obs, reward, terminated, truncated, info = self.env.step(action)
                self._elapsed += 1
                return obs, reward, terminated, truncated or self._elapsed >= self._max, info


        def make(id, max_episode_steps=None, **kwargs):
            env_spec = id if isinstance(id, EnvSpec) else registry[id]
            module, name = env_spec.entry_point.split(":")
            creator = getattr(importlib.import_module(module), name)
            mode = kwargs.get("render_mode")
            if mode is not None and mode not in creator.metadata.get("render_modes", []):
                raise ValueError(f"render_mode {mode!r} is not supported")
            env = creator(**{**env_spec.kwargs, **kwargs})
            steps = max_episode_steps or env_spec.max_episode_steps
            env.unwrapped.spec = dataclasses.replace(env_spec, max_episode_steps=steps,
                                                     kwargs={**env_spec.kwargs, **kwargs})
            return TimeLimit(env, steps) if steps else env
    ''',
    "pygame/__init__.py": '''
        """A stand-in pygame recording what ncp's "human" rendering shows."""
        from pygame import display, event, surfarray, time

        calls = []


        def init():
            calls.append("init")


        def quit():
            calls.append("quit")
    ''',
    "pygame/display.py": '''
        import pygame


        class Screen:
            def __init__(self, size):
                self.size, self.frames = size, []

            def blit(self, surface, at):
                self.frames.append(surface)


        screen = None


        def init():
            pass


        def set_mode(size):
            global screen
            screen = Screen(size)
            return screen


        def flip():
            pygame.calls.append("flip")


        def quit():
            pygame.calls.append("display.quit")
    ''',
    "pygame/event.py": "def pump():\n    pass\n",
    "pygame/surfarray.py": "def make_surface(array):\n    return array.copy()\n",
    "pygame/time.py": '''
        class Clock:
            def tick(self, fps):
                self.fps = fps
    ''',
}

SCRIPT = '''
import numpy as np

import gymnasium
import ncp
import pygame

# ncp's environments are gymnasium's: Env subclasses with gymnasium's Box, registered as ncp/.
env = ncp.make("mountaincar-gym", render_mode="rgb_array")
assert isinstance(env, gymnasium.Env) and isinstance(env, ncp.Env)
assert isinstance(env.observation_space, gymnasium.spaces.Box)
assert env.observation_space.dtype == np.float32 and env.action_space.dtype == np.float32
assert isinstance(env.spec, gymnasium.envs.registration.EnvSpec)
names = [name for name, _ in ncp.environments()] + ncp.tasks()
assert all("ncp/" + name in gymnasium.registry for name in names)
assert gymnasium.spec("ncp/mountaincar-gym").max_episode_steps == 999
assert gymnasium.spec("ncp/parking").max_episode_steps == 320
assert gymnasium.spec("ncp/MountainCar-rllab").max_episode_steps is None

made = gymnasium.make("ncp/mountaincar-gym", render_mode="rgb_array")
assert made.unwrapped.spec.id == "ncp/mountaincar-gym" and made.spec.max_episode_steps == 999
obs, info = made.reset(seed=3)
assert obs.dtype == np.float32 and made.observation_space.contains(obs)
np.testing.assert_array_equal(obs, ncp.make("MountainCarContinuous-v0").reset(seed=3)[0])
assert made.unwrapped.np_random.random() == np.random.default_rng(3).random()
frame = made.render()
assert frame.shape == (400, 600, 3) and frame.dtype == np.uint8
obs, reward, terminated, truncated, info = made.step(made.action_space.low)
assert made.observation_space.contains(obs) and isinstance(reward, float)

# A CircuitPolicy loop over gymnasium.make gives ncp.evaluate's returns, exactly.
exact = gymnasium.make("ncp/mountaincar-gym", dtype=np.float64)
policy = ncp.CircuitPolicy(task="mountaincar-gym", circuit="trained",
                           observation_space=exact.observation_space,
                           action_space=exact.action_space)
returns = []
for seed in ncp.episode_seeds(1, 3):
    obs, _ = exact.reset(seed=seed)
    policy.reset()
    total, done = 0.0, False
    while not done:
        obs, reward, terminated, truncated, _ = exact.step(policy.act(obs))
        total, done = total + reward, terminated or truncated
    returns.append(total)
expected = ncp.evaluate("mountaincar-gym", "trained", episodes=3, seed=1).environment_returns
assert returns == list(expected), (returns, expected)

# "human": every reset and step shows its frame in the (stand-in) pygame window.
human = gymnasium.make("ncp/parking", render_mode="human")
human.reset(seed=0)
assert human.render() is None
human.step([0.5, 0.0])
screen = pygame.display.screen
assert screen.size == (600, 400) and len(screen.frames) == 3
assert screen.frames[0].shape == (600, 400, 3)  # pygame's arrays are (width, height)
human.close()
assert pygame.calls[-2:] == ["display.quit", "quit"]
print("gymnasium path ok")
'''


def test_with_gymnasium(tmp_path):
    for name, text in FAKE.items():
        path = tmp_path / name
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(textwrap.dedent(text))
    env = dict(os.environ)
    paths = [os.path.abspath(p) for p in env.get("PYTHONPATH", "").split(os.pathsep) if p]
    env["PYTHONPATH"] = os.pathsep.join([str(tmp_path)] + paths)
    result = subprocess.run([sys.executable, "-c", SCRIPT], env=env, capture_output=True,
                            text=True, timeout=120, cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    assert "gymnasium path ok" in result.stdout


def test_without_gymnasium():
    import ncp

    if importlib.util.find_spec("gymnasium") is not None:
        pytest.skip("gymnasium is installed: the path without it is not this interpreter's")
    assert ncp.envs.gymnasium is None
    env = ncp.make("mountaincar-gym")
    assert type(env).__mro__[1] is object and isinstance(env.observation_space, ncp.Box)
    assert isinstance(env.spec, ncp.EnvSpec) and env.spec.entry_point == "ncp.envs:Env"
