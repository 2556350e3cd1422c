"""``ncp.CircuitPolicy``: a circuit as the policy of a Gymnasium loop of your own."""

import math

import numpy as np

from . import _ncp
from ._loading import circuit_of, parse_task, task_of
from ._ncp import Circuit, Error
from .envs import make


SPACES_TASK = "CircuitPolicy-spaces"  # the name errors give a mapping made from the spaces


def _flat_bounds(space, what):
    if space is None or not hasattr(space, "low") or not hasattr(space, "high"):
        raise TypeError(f"CircuitPolicy: {what} must be a Box (with low and high), got "
                        f"{type(space).__name__}")
    low = np.asarray(space.low, dtype=np.float64)
    high = np.asarray(space.high, dtype=np.float64)
    if low.ndim != 1 or low.shape != high.shape or low.size == 0:
        raise ValueError(f"CircuitPolicy: {what} must be a flat, non-empty Box; its low has "
                         f"shape {low.shape}")
    return low, high


def _channel(index_key, index, low, high, bound, names):
    """A [[sensory]] or [[motor]] table for one entry of a Box: two-sided over [low, high]
    (infinite ends: +-bound), one-sided when the entry cannot be negative."""
    lower = float(low) if math.isfinite(low) else -float(bound)  # float: repr is TOML
    upper = float(high) if math.isfinite(high) else float(bound)
    positive, negative = names
    if lower >= 0:  # never negative: one neuron
        upper = upper if upper > 0 else bound
        return f'{index_key} = {index}\npositive = "{positive}"\nupper = {upper!r}\n'
    if upper <= 0:  # never positive: a symmetric range keeps the values in it
        upper = -lower
    return (f'{index_key} = {index}\npositive = "{positive}"\nnegative = "{negative}"\n'
            f'lower = {lower!r}\nupper = {upper!r}\n')


def spaces_task(circuit, observation_space, action_space, *, bound=1.0, warmup_step=True,
                overrides=None):
    """A task mapping every observation and action entry onto the circuit's sensory and motor
    neurons in order (the library's rule for a circuit without the task's neuron names:
    docs/task-format.md), over the spaces' bounds; ``bound`` stands for infinite ones."""
    if not (isinstance(bound, (int, float)) and math.isfinite(bound) and bound > 0):
        raise ValueError(f"CircuitPolicy: bound must be a finite number above 0, got {bound!r}")
    obs_low, obs_high = _flat_bounds(observation_space, "observation_space")
    act_low, act_high = _flat_bounds(action_space, "action_space")
    taken = set(circuit.neuron_names)
    prefix = "space"
    while any(n.startswith(prefix) for n in taken):  # no name of the circuit: mapped in order
        prefix += "_"
    sections = [
        f'name = "{SPACES_TASK}"\nenvironment = "spaces"\nhorizon = 1000\n'
        '[model]\ngap_junctions = "bidirectional"\nsensory_saturation = false\n'
        f'motor_v_lo = -60.0\nwarmup_step = {"true" if warmup_step else "false"}\n'
        '[objective]\nrollouts = 1\nfilter = 1\n[success]\nthreshold = 0.0\n']
    for i, (lo, hi) in enumerate(zip(obs_low, obs_high)):
        sections.append("[[sensory]]\n" + _channel(
            "observation", i, lo, hi, bound, (f"{prefix}.o{i}+", f"{prefix}.o{i}-")))
    for i, (lo, hi) in enumerate(zip(act_low, act_high)):
        sections.append("[[motor]]\n" + _channel(
            "action", i, lo, hi, bound, (f"{prefix}.a{i}+", f"{prefix}.a{i}-")))
    return parse_task("".join(sections), "<CircuitPolicy spaces>", overrides)


def _spaces_environment(observation_space, action_space):
    """A class whose instances hold only the spaces: ncp.Policy reads the sizes from them."""

    class Spaces:
        def __init__(self):
            self.observation_space, self.action_space = observation_space, action_space

        def reset(self, seed=None):
            raise Error("CircuitPolicy: the spaces are not an environment")

        step = reset

    return Spaces


class CircuitPolicy:
    """A circuit policy for your own loop: ``reset()`` at every episode start, then
    ``act(observation) -> action`` (an array of ``action_space``'s dtype) at every step.

    With ``task`` (a name, file or :class:`Task`) the task's mapping is used (and ``circuit``
    None is the task's own, "trained" ncp's trained one); the spaces default to those of
    ``ncp.make(task)``. Without ``task``, ``circuit`` (a :class:`Circuit`, file or built-in name)
    and both spaces are needed: every observation entry goes onto the circuit's sensory neurons
    in order (two per entry that can be negative, one otherwise) and every action entry onto
    its motor neurons, over the spaces' bounds (``bound`` for infinite ones). The task's warm-up
    step (one discarded step on the first observation) is done by the first ``act`` after
    ``reset()``, so a loop over ``ncp.make(task)`` runs exactly ``ncp.evaluate``'s episodes.
    """

    def __init__(self, circuit=None, observation_space=None, action_space=None, *, task=None,
                 overrides=None, bound=1.0, warmup_step=True):
        if task is not None:
            task = task_of(task, overrides)
            circuit = circuit_of(circuit, task)
            if observation_space is None or action_space is None:
                env = make(task)
                if observation_space is None:
                    observation_space = env.observation_space
                if action_space is None:
                    action_space = env.action_space
        else:
            if circuit is None:
                raise ValueError("CircuitPolicy: circuit is needed without task= (a Circuit, a "
                                 "file or a built-in name such as 'tw')")
            if not isinstance(circuit, Circuit):
                circuit = Circuit.load(str(circuit))
            task = spaces_task(circuit, observation_space, action_space, bound=bound,
                               warmup_step=warmup_step, overrides=overrides)
        _flat_bounds(observation_space, "observation_space")
        _flat_bounds(action_space, "action_space")
        self.task, self.observation_space, self.action_space = task, observation_space, action_space
        self._policy = _ncp.Policy(task, circuit,
                                   _spaces_environment(observation_space, action_space))
        self._observation_size = self._policy.observation_size

    def reset(self):
        """Every neuron back to rest; the next ``act`` does the task's warm-up step."""
        self._policy.reset()

    def act(self, observation):
        observation = np.asarray(observation)
        if observation.shape != (self._observation_size,):
            raise ValueError(f"CircuitPolicy.act: observation has shape {observation.shape}, "
                             f"expected ({self._observation_size},)")
        return self._policy.step(observation).astype(self.action_space.dtype)

    __call__ = act

    @property
    def potentials(self):
        """Membrane potentials (mV) after the last step, in the circuit's neuron order."""
        return self._policy.potentials

    @property
    def circuit(self):
        return self._policy.circuit

    @property
    def neuron_names(self):
        return self._policy.neuron_names

    @property
    def warmup_step(self):
        return self._policy.warmup_step

    def __repr__(self):
        label = "from the spaces" if self.task.name == SPACES_TASK else self.task.name
        return (f"<ncp.CircuitPolicy {label}: {self._observation_size} observations -> "
                f"{self._policy.action_size} actions>")
