"""Every command of the README's "Using it" block runs on a clean clone: in a directory with
`build` (the real build) and nothing else, in particular no ../shared (the original release's
files), each command in the block's order exits 0. Budgets are cut to seconds; every other
argument is the README's."""

import pathlib
import shlex
import subprocess

import numpy as np

import ncp

README = pathlib.Path(__file__).resolve().parents[2] / "README.md"

# The budget options that make each command quick, set whether or not the README gives them.
BUDGETS = {
    "train": {"--agents": "2", "--iterations": "3"},
    "compare": {"--agents": "2", "--iterations": "3"},
    "run": {"--episodes": "2"},
    "evaluate": {"--episodes": "2"},
    "analyze": {"--episodes": "2"},
}


def using_it_commands(text):
    """The commands of the first ```sh block under "## Using it", each as its words (a line
    ending in a backslash continues on the next; `#` starts a comment)."""
    section = text.split("\n## Using it\n", 1)[1].split("\n## ", 1)[0]
    block = section.split("```sh\n", 1)[1].split("```", 1)[0]
    lines = block.replace("\\\n", " ").splitlines()
    return [words for words in (shlex.split(line, comments=True) for line in lines) if words]


def with_budget(words):
    budget = BUDGETS.get(words[1], {}) if words[0] == "build/ncp" and len(words) > 1 else {}
    words = list(words)
    for option, value in budget.items():
        if option in words:
            words[words.index(option) + 1] = value
        else:
            words += [option, value]
    return words


def task_reading(commands, file):
    """The task of the first ncp command that names `file`."""
    return next(words[2] for words in commands if words[0] == "build/ncp" and file in words)


def write_users_files(clone, cli, commands):
    """The inputs the README's commands take from the user: a circuit in the original format
    (the TW circuit), a population of parameter vectors (two copies of the task's circuit), an
    observation table (two rows of the task's width)."""
    named = {word for words in commands for word in words}
    if "C.bnn" in named:
        subprocess.run([cli, "circuit", "convert", "tw", str(clone / "C.bnn")], check=True,
                       capture_output=True)
    if "thetas.npy" in named:
        structure = ncp.population_circuit(ncp.load_task(task_reading(commands, "thetas.npy")))
        np.save(clone / "thetas.npy", np.stack([structure.parameters] * 2))
    if "obs.csv" in named:
        width = ncp.make(task_reading(commands, "obs.csv")).observation_space.shape[0]
        rows = [",".join(str(0.01 * (r + k)) for k in range(width)) for r in range(2)]
        (clone / "obs.csv").write_text("\n".join(rows) + "\n")


def test_using_it_runs_on_a_clean_clone(tmp_path, cli):
    commands = using_it_commands(README.read_text())
    assert len(commands) >= 10, commands  # the block was found, not some other
    clone = tmp_path / "clone"
    clone.mkdir()
    (clone / "build").symlink_to(pathlib.Path(cli).resolve().parent, target_is_directory=True)
    assert not (clone.parent / "shared").exists()
    write_users_files(clone, cli, commands)
    failed = []
    for words in commands:
        words = with_budget(words)
        result = subprocess.run(words, cwd=clone, capture_output=True, text=True, timeout=300)
        if result.returncode != 0:
            failed.append("%s: exit %d: %s" % (shlex.join(words), result.returncode,
                                               result.stderr.strip()[-500:]))
    assert not failed, "\n".join(failed)
