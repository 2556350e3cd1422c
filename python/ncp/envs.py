"""ncp's built-in environments as Gymnasium environments: ``ncp.make`` and ``ncp.Env``.

One naming for tasks and environments: ``make("mountaincar-gym")`` is the task's environment
truncated at the task's horizon (the episodes ``ncp run`` runs),
``make("MountainCarContinuous-v0")`` the environment alone. When ``gymnasium`` is importable, ``Env`` is a ``gymnasium.Env``, its
spaces are ``gymnasium.spaces.Box`` and every name is registered as ``ncp/NAME`` (so
``gymnasium.make("ncp/mountaincar-gym")`` works); without it, the same protocol with
``ncp.Box``. See docs/python.md "Environments".
"""

import dataclasses
import importlib.util
import numbers
import os
import warnings

import numpy as np

from . import _ncp, rendering
from ._loading import task_of
from ._ncp import Error, Task
from .spaces import Box

try:
    import gymnasium
except ImportError:
    gymnasium = None

# The observation and action dtypes of the environments ncp rebuilt, as their originals
# declare them (Gym's and Roboschool's Box default to float32; Gymnasium's and Gym 0.21's MuJoCo
# environments observe float64 and act float32; rllab uses float64; the parking simulator
# computes in float32). The dynamics run in float64 in any case (float32 for parking).
DTYPES = {
    "MountainCarContinuous-v0": (np.float32, np.float32),
    "RoboschoolInvertedPendulum-v1": (np.float32, np.float32),
    "InvertedPendulum-v5": (np.float64, np.float32),
    "MountainCar-rllab": (np.float64, np.float64),
    "CartPole-rllab": (np.float64, np.float64),
    "Parking": (np.float32, np.float32),
    "HalfCheetah-v5": (np.float64, np.float32),
    "HalfCheetah-v2": (np.float64, np.float32),
}
NAMESPACE = "ncp/"
ENTRY_POINT = "ncp.envs:Env"


@dataclasses.dataclass
class EnvSpec:
    """What ``env.spec`` holds without gymnasium (gymnasium's own EnvSpec when it is there)."""
    id: str
    entry_point: str = ENTRY_POINT
    max_episode_steps: int = None
    kwargs: dict = dataclasses.field(default_factory=dict)
    reward_threshold: float = None
    nondeterministic: bool = False


def resolve(name, overrides=None):
    """``(environment id, task or None)`` for an environment id, a task (name, file or
    :class:`Task`), either with the ``ncp/`` prefix of the Gymnasium registry."""
    if isinstance(name, Task):
        return name.environment, task_of(name, overrides)
    if not isinstance(name, str):
        raise TypeError(f"make: name must be a task or environment name (str), got "
                        f"{type(name).__name__}")
    name = name[len(NAMESPACE):] if name.startswith(NAMESPACE) else name
    environments = [e for e, _ in _ncp.environments()]
    if name in environments:
        if overrides:
            raise Error(f"make: overrides apply to tasks; {name!r} is an environment")
        return name, None
    if name in _ncp.tasks() or os.path.isfile(name):
        task = task_of(name, overrides)
        return task.environment, task
    raise Error(f"make: unknown environment {name!r}: neither a task ({', '.join(_ncp.tasks())}) "
                f"nor an environment ({', '.join(environments)})")


def max_episode_steps(time_limit, task):
    """Where an episode is truncated: the environment's own limit, or the task's horizon."""
    limits = [n for n in (time_limit, task.horizon if task is not None else 0) if n > 0]
    return min(limits) if limits else None


def _dtypes(environment, dtype):
    if dtype is None:
        return DTYPES.get(environment, (np.float64, np.float64))
    if np.dtype(dtype) not in (np.float32, np.float64):
        raise ValueError(f"dtype: expected None (the original environment's), numpy.float32 or "
                         f"numpy.float64, got {dtype!r}")
    return np.dtype(dtype).type, np.dtype(dtype).type


def _box(bounds, dtype):
    low, high = (np.asarray(b, dtype=dtype) for b in bounds)
    if gymnasium is not None:
        return gymnasium.spaces.Box(low=low, high=high, dtype=dtype)
    return Box(low, high, dtype=dtype)


def _spec(spec_id, steps, kwargs):
    registration = getattr(getattr(gymnasium, "envs", None), "registration", None)
    if getattr(registration, "EnvSpec", None) is not None:
        try:
            return registration.EnvSpec(id=spec_id, entry_point=ENTRY_POINT,
                                        max_episode_steps=steps, kwargs=kwargs)
        except Exception:  # noqa: BLE001  (a task file's name that is no gymnasium id)
            pass
    return EnvSpec(id=spec_id, max_episode_steps=steps, kwargs=kwargs)


class Env(gymnasium.Env if gymnasium is not None else object):
    """A built-in environment (or a task's) with Gymnasium's API.

    ``reset(seed=s)`` starts exactly the episode C++ starts with seed ``s``; ``step`` returns
    ``(obs, reward, terminated, truncated, info)``, truncated at the environment's time limit
    and, when made from a task, at its horizon. Observations and actions have the original
    environment's dtype (``DTYPES``) unless ``dtype`` says otherwise: ``dtype=np.float64``
    returns the exact values ncp's rollouts see.
    """

    metadata = {"render_modes": ["human", "rgb_array"], "render_fps": 30}

    def __init__(self, name="MountainCarContinuous-v0", render_mode=None, dtype=None,
                 overrides=None, width=600, height=400):
        environment, self.task = resolve(name, overrides)
        self._raw = _ncp._Env(environment)
        if render_mode not in (None, "human", "rgb_array"):
            raise ValueError(f"render_mode: expected None, 'human' or 'rgb_array', got "
                             f"{render_mode!r}")
        if render_mode == "human" and importlib.util.find_spec("pygame") is None:
            raise Error("render_mode='human' needs pygame, which is not importable here; "
                        "render_mode='rgb_array' returns the frames as arrays")
        for what, pixels in (("width", width), ("height", height)):
            if isinstance(pixels, bool) or not isinstance(pixels, numbers.Integral) or pixels < 1:
                raise ValueError(f"{what}: expected a whole number of pixels (1 or more), got "
                                 f"{pixels!r}")
        self.render_mode, self._size = render_mode, (int(width), int(height))
        observation_dtype, action_dtype = _dtypes(environment, dtype)
        self.observation_space = _box(self._raw.observation_bounds, observation_dtype)
        self.action_space = _box(self._raw.action_bounds, action_dtype)
        self._horizon = self.task.horizon if self.task is not None else 0
        self.metadata = dict(self.metadata, render_fps=rendering.FRAMES_PER_SECOND[self._raw.scene])
        label = self.task.name if self.task is not None else environment
        kwargs = {"name": name if isinstance(name, str) else label}
        if dtype is not None:
            kwargs["dtype"] = dtype
        self.spec = _spec(NAMESPACE + label, max_episode_steps(self._raw.time_limit, self.task),
                          kwargs)
        self._np_random, self._np_random_seed = None, None
        self._observation, self._running, self._steps = None, False, 0
        self._trail, self._distance, self._window = [], 0.0, None

    # Gymnasium's attributes.
    @property
    def np_random(self):
        """A numpy Generator, seeded by ``reset(seed=...)`` as Gymnasium seeds it (ncp's own
        dynamics draw from the episode seed, not from it)."""
        if self._np_random is None:  # as Gymnasium: fresh entropy, kept as the seed
            entropy = np.random.SeedSequence()
            self._np_random = np.random.Generator(np.random.PCG64(entropy))
            self._np_random_seed = entropy.entropy
        return self._np_random

    @np_random.setter
    def np_random(self, value):
        self._np_random, self._np_random_seed = value, -1

    @property
    def np_random_seed(self):
        if self._np_random is None:
            self.np_random  # noqa: B018  (creates it, as Gymnasium does)
        return self._np_random_seed

    @property
    def unwrapped(self):
        return self

    @property
    def name(self):
        """The environment's id (for a task: its environment)."""
        return self._raw.name

    @property
    def time_limit(self):
        """Steps after which the environment itself truncates (0: none of its own)."""
        return self._raw.time_limit

    def reset(self, *, seed=None, options=None):
        """``-> (observation, info)``. Without a seed, the next of a deterministic sequence
        derived from the last seed (0 at first). ``options`` is accepted and unused."""
        if seed is not None and (isinstance(seed, bool) or not isinstance(seed, numbers.Integral)
                                 or seed < 0 or seed >= 2**64):
            raise Error(f"reset: seed must be a whole number from 0 to 2**64 - 1 or None, got "
                        f"{seed!r}")
        if seed is not None:
            self._np_random, self._np_random_seed = np.random.default_rng(int(seed)), int(seed)
        observation, info = self._raw.reset(None if seed is None else int(seed))
        self._observation, self._running, self._steps = observation, True, 0
        self._trail, self._distance = [tuple(observation[:2])], 0.0
        if self.render_mode == "human":
            self.render()
        return observation.astype(self.observation_space.dtype), info

    def step(self, action):
        """``-> (observation, reward, terminated, truncated, info)``."""
        if not self._running:
            raise Error(f"{self.name}: call reset() before step() (and after an episode ends)")
        observation, reward, terminated, truncated, info = self._raw.step(action)
        self._steps += 1
        truncated = truncated or (self._horizon > 0 and self._steps >= self._horizon)
        self._running = not (terminated or truncated)
        self._advance_scene(observation)
        if self.render_mode == "human":
            self.render()
        return observation.astype(self.observation_space.dtype), reward, terminated, truncated, info

    def _advance_scene(self, observation):
        # What a frame needs beyond the observation: the rover's path, the cheetah's x.
        if self._raw.scene == "rover":
            self._trail.append(tuple(observation[:2]))
        elif self._raw.scene == "half_cheetah":
            self._distance += 0.05 * self._observation[8]
        self._observation = observation

    def render(self):
        """An ``(height, width, 3)`` uint8 image of the current state with
        ``render_mode="rgb_array"``; with ``"human"`` the frame is shown (pygame) and None
        returned. None before the first reset."""
        if self.render_mode is None:
            warnings.warn("render() without a render_mode: make the environment with "
                          "render_mode='rgb_array' (or 'human')", stacklevel=2)
            return None
        if self._observation is None:
            return None
        width, height = self._size
        frame = rendering.draw(self._raw.scene, self._observation, landmarks=self._raw.landmarks,
                               trail=self._trail, distance=self._distance, width=width,
                               height=height)
        if self.render_mode == "rgb_array":
            return frame
        if self._window is None:
            self._window = rendering.HumanWindow(self.metadata["render_fps"])
        self._window.show(frame)
        return None

    def close(self):
        if self._window is not None:
            self._window.close()
            self._window = None

    def __enter__(self):
        return self

    def __exit__(self, *args):
        self.close()
        return False

    def __repr__(self):
        label = f"{self.task.name} ({self.name})" if self.task is not None else self.name
        return f"<ncp.Env {label}>"

    __str__ = __repr__


def make(name, *, render_mode=None, dtype=None, overrides=None, width=600, height=400):
    """A built-in environment, or a task's (its horizon truncates the episodes), by name:
    ``make("mountaincar-gym")``, ``make("MountainCarContinuous-v0")``, a task file or a
    :class:`Task`. ``render_mode``: None, ``"rgb_array"`` or ``"human"`` (needs pygame);
    ``dtype``: None for the original environment's dtypes, or ``np.float64``."""
    return Env(name, render_mode=render_mode, dtype=dtype, overrides=overrides, width=width,
               height=height)


def register_with_gymnasium():
    """Registers every task and environment as ``ncp/NAME`` (done when ncp is imported with
    gymnasium importable; again is harmless)."""
    if gymnasium is None:
        return
    registry = getattr(gymnasium, "registry", {})
    names = [e for e, _ in _ncp.environments()] + list(_ncp.tasks())
    limits = {}
    for name in names:
        if NAMESPACE + name in registry:
            continue
        environment, task = resolve(name)
        if environment not in limits:
            limits[environment] = _ncp._Env(environment).time_limit
        gymnasium.register(id=NAMESPACE + name, entry_point=ENTRY_POINT,
                           max_episode_steps=max_episode_steps(limits[environment], task),
                           kwargs={"name": name})


register_with_gymnasium()
