"""Tasks and circuits from what the user passes (a name, a path, an object), shared by the
package's modules."""

import os

from ._ncp import Circuit, Error, Network, Task
from . import _ncp


def override_strings(overrides):
    """``{"model.sensory_saturation": True}`` or ``["key=value", ...]`` as the CLI's --set."""
    if overrides is None:
        return []
    if isinstance(overrides, str):
        return [overrides]
    if isinstance(overrides, dict):
        return [f"{key}={toml_value(value)}" for key, value in overrides.items()]
    return [str(o) for o in overrides]


def toml_value(value):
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
    return _ncp._load_task(str(path_or_name), override_strings(overrides))


def parse_task(text, source="<string>", overrides=None):
    """A task from TOML text."""
    return _ncp._parse_task(text, source, override_strings(overrides))


def task_of(task, overrides):
    if isinstance(task, Task):
        if overrides:
            raise Error("overrides apply while loading a task: pass its name or path instead")
        return task
    return load_task(task, overrides)


def circuit_of(circuit, task):
    """None (the task's own), a Circuit or Network, "trained" (ncp's trained circuit of the
    task), or a file (a circuit or a network file) or built-in name."""
    if circuit is None or isinstance(circuit, (Circuit, Network)):
        return circuit
    if _ncp._is_network_file(os.fspath(circuit)):
        return Network.load(os.fspath(circuit))
    return task.load_circuit(os.fspath(circuit))
