"""Neuronal circuit policies (Lechner, Hasani, Grosu 2018) from Python.

The C++ library ``ncp`` through pybind11: circuits, built-in environments with Gymnasium's API
(``gymnasium.Env`` subclasses when gymnasium is importable), tasks, circuit policies,
evaluation of single circuits and of populations, and the random-search trainer. See
docs/python.md.

Every error ncp reports (a malformed file, an unknown name, an out-of-range option) is raised
as :class:`ncp.Error`, a subclass of :class:`ValueError`, with the C++ message.
"""

import numbers
import os

from . import spaces
from ._ncp import (  # noqa: F401  (re-exported)
    AgentResult,
    Circuit,
    Error,
    Evaluation,
    MeanStd,
    Network,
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
    population_seed,
    task_text,
    tasks,
)
from . import _ncp
from ._loading import circuit_of as _circuit, load_task, parse_task, task_of as _task
from ._loading import override_strings as _override_strings
from .circuit_policy import CircuitPolicy
from .envs import DTYPES, Env, EnvSpec, make
from .spaces import Box

__all__ = [
    "AgentResult", "Box", "CircuitPolicy", "Circuit", "DTYPES", "Env", "EnvSpec", "Error",
    "Evaluation", "MeanStd", "Network", "Neuron", "Policy", "Progress", "ReturnStats", "Synapse", "Task",
    "TrainResult", "environments", "episode_seeds", "evaluate", "evaluate_population",
    "generate_auto_ncp", "generate_full_circuit", "generate_ncp", "generate_random_circuit",
    "load_circuit", "load_policy", "load_task", "make", "parse_task", "population_circuit", "population_seed",
    "spaces", "task_text", "tasks", "trace", "train", "tw_circuit",
]


def load_circuit(path_or_name):
    """A .ncp or original .bnn file (str or path), or a built-in circuit name ("tw", ...)."""
    return Circuit.load(os.fspath(path_or_name))


def load_policy(path):
    """A policy file: a :class:`Network` (``ncp train --policy``'s network.json) or a
    :class:`Circuit` (.ncp, .bnn, or a built-in name)."""
    path = os.fspath(path)
    return Network.load(path) if _ncp._is_network_file(path) else Circuit.load(path)


def tw_circuit():
    """The untrained tap-withdrawal (TW) circuit of C. elegans."""
    return Circuit.tw()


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


def train(task=None, circuit=None, *, agents=0, iterations=-1, threads=0, seed=None, out=None,
          resume=False, overrides=None, env=None, progress=None, method=None, policy=None,
          stop_when_solved=False):
    """Trains an ensemble of circuits by random search, as ``ncp train``.

    The options are the CLI's: ``agents`` and ``iterations`` (0 / -1: the task's), ``threads``
    (0: all cores), ``seed`` (None: 1), ``out`` (a directory for checkpoints, curves, circuits
    and summary.json; None keeps nothing on disk), ``resume`` (continue the run in ``out``),
    ``overrides`` (``--set``), ``method`` (``--method``: "restarts", the default, or "paper";
    None: the task's), ``stop_when_solved`` (``--stop-when-solved``: each agent stops once it is
    solved instead of running its whole budget). ``env`` trains on an environment written in Python (its class
    or a factory function); with it, ``threads=0`` means one thread, as the GIL serialises
    Python environments anyway.

    ``train(out=DIR, resume=True)`` without a task continues the run in DIR from its own record
    (run.json: task, circuit or network, seed, agents, iterations, settings), as ``ncp train
    --out DIR --resume``; larger ``agents`` or ``iterations`` extend it, ``overrides`` and
    ``seed`` must agree with the run, and a run on a Python environment needs ``env`` again.

    ``policy`` (``--policy``): None or "circuit" trains ``circuit``; "mlp:8", "mlp:32,32",
    "mlp" or "lstm:8" trains a new baseline :class:`Network` of that shape instead (``circuit``
    may then be None only; pass a Network as ``circuit`` to continue training one). Each agent's
    result is in ``agents[i].policy``, the best in ``best_policy``.

    ``progress(p)`` is called with a :class:`Progress` after every iteration of every agent,
    from the trainer's threads (one at a time); on ``resume`` first once per checkpointed agent
    with ``p.queued`` True (its state before a thread takes it). Returning False stops the run
    soon, as does Ctrl-C or an exception in it (raised once the checkpoints are written). Returns a
    :class:`TrainResult`; ``interrupted`` is True when stopped early.
    """
    if task is None:
        return _train_from_record(out, resume, circuit, policy, agents, iterations, threads, seed,
                                  overrides, env, progress, method, stop_when_solved)
    if method is not None or stop_when_solved:
        if isinstance(task, Task):
            raise Error("train: method and stop_when_solved apply while loading a task: pass its "
                        "name or path, or load it with overrides={'search.method': ...}")
        overrides = _override_strings(overrides) + _search_options(method, stop_when_solved)
    task = _task(task, overrides)
    initial = _circuit(circuit, task)
    if policy is not None and policy != "circuit":
        if circuit is not None:
            raise Error(f"train: policy={policy!r} trains a new network: pass circuit=None, or "
                        "the Network itself as circuit to continue training it")
        initial = _ncp._make_network(task, policy, _env_factory(env))
    return _ncp._train(task, initial, agents, iterations,
                       _threads(threads, env),
                       1 if seed is None else seed, None if out is None else str(out), resume,
                       _env_factory(env), progress)


def _search_options(method, stop_when_solved):
    """``method=`` and ``stop_when_solved=`` as the CLI's --method and --stop-when-solved."""
    options = [] if method is None else [f"search.method={method}"]
    return options + (["search.stop_when_solved=true"] if stop_when_solved else [])


def _train_from_record(out, resume, circuit, policy, agents, iterations, threads, seed, overrides,
                       env, progress, method, stop_when_solved):
    if out is None or not resume:
        raise Error("train: a task is needed, except to continue a run from its record: "
                    "train(out=DIR, resume=True)")
    if circuit is not None or policy is not None:
        raise Error(f"train: resume without a task continues the run in {out} with its own "
                    f"{'circuit' if circuit is not None else 'policy'}: drop it, or give the "
                    "run's task as well")
    run = _ncp._recorded_run(str(out))
    extra = _override_strings(overrides) + _search_options(method, stop_when_solved)
    task = _task(run["task"], run["overrides"] + extra)
    return _ncp._train(task, run["policy"], agents if agents > 0 else run["agents"],
                       iterations if iterations >= 0 else run["iterations"],
                       _threads(threads, env), run["seed"] if seed is None else seed, str(out),
                       True, _env_factory(env), progress)


def population_circuit(task, circuit=None, *, overrides=None):
    """The circuit whose parameters a row of :func:`evaluate_population` holds: ``circuit``
    (None: the task's own), with a zero projection of the task's shape when the task maps
    through one and the circuit has none. Its ``parameters``, ``parameter_kinds`` and
    ``parameter_bounds`` say what each column is and where it may go."""
    task = _task(task, overrides)
    return _ncp._population_circuit(task, _circuit(circuit, task))


def _whole(value, name, minimum):
    if isinstance(value, bool) or not isinstance(value, numbers.Integral) or value < minimum:
        raise Error(f"evaluate_population: {name} must be a whole number of at least {minimum}, "
                    f"got {value!r}")
    return int(value)


def evaluate_population(task, thetas, *, episodes=None, seed=0, circuit=None, threads=None,
                        common_seeds=False, overrides=None):
    """The objective estimate of every row of ``thetas``, a ``(P, D)`` array of parameter
    vectors of ``circuit`` (D = ``len(population_circuit(task, circuit).parameters)``): a
    ``(P,)`` float64 array, each the mean of the worst k of its N training returns, as the
    trainer estimates a candidate (N = ``episodes``, None: the task's ``rollouts``; k its
    ``filter``, at most N).

    Candidate ``i`` runs the episodes of ``ncp.evaluate(task, ..., seed=population_seed(seed,
    i))`` (with ``common_seeds=True`` every candidate those of ``seed`` itself), so the results
    depend on ``seed`` and the rows only: not on ``threads`` (None or 0: every core). The
    candidates run in parallel on the C++ engine with the GIL released. A row that is not
    finite or leaves its parameter's bounds raises :class:`ncp.Error` naming its row and column.
    """
    task = _task(task, overrides)
    episodes = 0 if episodes is None else _whole(episodes, "episodes", 1)
    seed = _whole(seed, "seed", 0)
    threads = 0 if threads is None else _whole(threads, "threads", 0)
    return _ncp._evaluate_population(task, _circuit(circuit, task), thetas, episodes, seed,
                                     bool(common_seeds), threads)
