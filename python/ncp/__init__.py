"""Neuronal circuit policies (Lechner, Hasani, Grosu 2018) from Python.

The C++ library ``ncp`` through pybind11: circuits, built-in environments with the Gymnasium
conventions, tasks, evaluation and the random-search trainer. See docs/python.md.

Every error ncp reports (a malformed file, an unknown name, an out-of-range option) is raised
as :class:`ncp.Error`, a subclass of :class:`ValueError`, with the C++ message.
"""

import os

from . import spaces
from ._ncp import (  # noqa: F401  (re-exported)
    AgentResult,
    Circuit,
    Env,
    Error,
    Evaluation,
    MeanStd,
    Neuron,
    Progress,
    ReturnStats,
    Synapse,
    Task,
    TrainResult,
    environments,
    episode_seeds,
    generate_auto_ncp,
    generate_full_circuit,
    generate_ncp,
    generate_random_circuit,
    make,
    task_text,
    tasks,
)
from . import _ncp
from .spaces import Box

__all__ = [
    "AgentResult", "Box", "Circuit", "Env", "Error", "Evaluation", "MeanStd", "Neuron", "Policy",
    "Progress", "ReturnStats", "Synapse", "Task", "TrainResult", "environments", "episode_seeds",
    "evaluate", "generate_auto_ncp", "generate_full_circuit", "generate_ncp",
    "generate_random_circuit", "load_circuit", "load_task", "make", "parse_task", "spaces", "task_text", "tasks",
    "trace", "train", "tw_circuit",
]


def load_circuit(path_or_name):
    """A .ncp or original .bnn file (str or path), or a built-in circuit name ("tw", ...)."""
    return Circuit.load(os.fspath(path_or_name))


def tw_circuit():
    """The untrained tap-withdrawal (TW) circuit of C. elegans."""
    return Circuit.tw()


def _override_strings(overrides):
    """``{"model.sensory_saturation": True}`` or ``["key=value", ...]`` as the CLI's --set."""
    if overrides is None:
        return []
    if isinstance(overrides, str):
        return [overrides]
    if isinstance(overrides, dict):
        return [f"{key}={_toml_value(value)}" for key, value in overrides.items()]
    return [str(o) for o in overrides]


def _toml_value(value):
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, float)):
        return repr(value)
    if isinstance(value, str):
        return '"' + value.replace("\\", "\\\\").replace('"', '\\"') + '"'
    raise Error(f"override value {value!r}: expected a bool, number or string")


def load_task(path_or_name, overrides=None):
    """A task file or a built-in task (see :func:`tasks`), with optional overrides.

    ``overrides`` are the CLI's ``--set`` assignments: a dict ``{"dotted.key": value}`` or a
    list of ``"dotted.key=value"`` strings, applied to the TOML before it is read.
    """
    return _ncp._load_task(str(path_or_name), _override_strings(overrides))


def parse_task(text, source="<string>", overrides=None):
    """A task from TOML text."""
    return _ncp._parse_task(text, source, _override_strings(overrides))


def _task(task, overrides):
    if isinstance(task, Task):
        if overrides:
            raise Error("overrides apply while loading a task: pass its name or path instead")
        return task
    return load_task(task, overrides)


def _circuit(circuit, task):
    """None (the task's own), a Circuit, "trained" (ncp's trained circuit of the task), or a
    file or built-in name."""
    if circuit is None or isinstance(circuit, Circuit):
        return circuit
    return task.load_circuit(os.fspath(circuit))


def _env_factory(env):
    """A class or zero-argument function making new environments; not an instance."""
    if env is None:
        return None
    if not isinstance(env, type) and hasattr(env, "step") and hasattr(env, "reset"):
        raise Error("env: pass the environment's class or a function making new instances, not "
                    "an instance (parallel episodes need one environment each)")
    if not callable(env):
        raise Error(f"env: expected a class or function, got {type(env).__name__}")
    return env


class Policy(_ncp.Policy):
    """A circuit policy on a task's mapping: ``step(observation) -> action``.

    ``task`` is a :class:`Task`, name or file; ``circuit`` None for the task's own; ``env`` a
    Python environment class (only its spaces are read, to check the mapping).
    When the task has ``warmup_step``, the first ``step`` after construction or ``reset()``
    first runs one discarded step on the same observation, as the evaluator does: stepping
    by hand gives the evaluator's returns.
    """

    def __init__(self, task, circuit=None, env=None, overrides=None):
        task = _task(task, overrides)
        super().__init__(task, _circuit(circuit, task), _env_factory(env))


def _threads(threads, env):
    """Python environments run one at a time anyway (the GIL), and handing the GIL between
    threads at every step costs several times the step itself: one thread unless asked."""
    return 1 if env is not None and threads == 0 else threads


def evaluate(task, circuit=None, *, episodes=100, seed=1, env=None, threads=0, overrides=None):
    """Fresh episodes of a circuit on a task, as ``ncp run``; returns an :class:`Evaluation`.

    ``task`` is a :class:`Task`, a built-in task name or a task file; ``circuit`` a
    :class:`Circuit`, a file or built-in name, "trained" (ncp's own trained circuit of the task),
    or None for the task's own. ``env`` replaces the
    task's environment by one written in Python (its class or a factory function); with it,
    ``threads=0`` means one thread.
    """
    task = _task(task, overrides)
    return _ncp._evaluate(task, _circuit(circuit, task), episodes, seed, _env_factory(env),
                          _threads(threads, env))


def trace(task, circuit=None, *, seed=1, env=None, overrides=None):
    """One episode with every step recorded: a dict of numpy arrays (observations, actions,
    rewards, potentials; one row per step) and the episode's return and length."""
    task = _task(task, overrides)
    return _ncp._trace(task, _circuit(circuit, task), seed, _env_factory(env))


def train(task, circuit=None, *, agents=0, iterations=-1, threads=0, seed=1, out=None,
          resume=False, overrides=None, env=None, progress=None, method=None):
    """Trains an ensemble of circuits by random search, as ``ncp train``.

    The options are the CLI's: ``agents`` and ``iterations`` (0 / -1: the task's), ``threads``
    (0: all cores), ``seed``, ``out`` (a directory for checkpoints, curves, circuits and
    summary.json; None keeps nothing on disk), ``resume`` (continue the run in ``out``),
    ``overrides`` (``--set``), ``method`` (``--method``: "restarts", the default, or "paper";
    None: the task's). ``env`` trains on an environment written in Python (its class
    or a factory function); with it, ``threads=0`` means one thread, as the GIL serialises
    Python environments anyway.

    ``progress(p)`` is called with a :class:`Progress` after every iteration of every agent,
    from the trainer's threads (one at a time). Returning False stops the run soon, as does
    Ctrl-C or an exception in it (raised once the checkpoints are written). Returns a
    :class:`TrainResult`; ``interrupted`` is True when stopped early.
    """
    if method is not None:
        if isinstance(task, Task):
            raise Error("train: method applies while loading a task: pass its name or path, or "
                        "load it with overrides={'search.method': ...}")
        overrides = _override_strings(overrides) + [f"search.method={method}"]
    task = _task(task, overrides)
    return _ncp._train(task, _circuit(circuit, task), agents, iterations,
                       _threads(threads, env),
                       seed, None if out is None else str(out), resume, _env_factory(env),
                       progress)
