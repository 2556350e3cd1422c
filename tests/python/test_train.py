"""ncp.train from Python: the CLI's options, progress, stopping, resuming, the GIL."""

import json
import os
import signal
import threading
import time

import numpy as np
import pytest

import ncp

# A small budget on the real mountain car (as the C++ trainer tests use).
SMALL = {"horizon": 150, "objective.rollouts": 6, "objective.filter": 3,
         "search.eval_interval": 10, "search.eval_episodes": 4, "search.stall_limit": 5,
         "success.episodes": 8, "sensory[1].bound": 0.05}


def test_train_writes_the_run_directory_and_resumes(tmp_path):
    out = tmp_path / "run"
    result = ncp.train("mountaincar-gym", agents=2, iterations=20, seed=4, threads=2, out=out,
                       overrides=SMALL)
    assert not result.interrupted
    assert len(result.agents) == 2 and 0 <= result.best_agent < 2
    for name in ("run.json", "summary.json", "best.ncp", "agent-00/curve.csv",
                 "agent-01/circuit.ncp", "agent-01/checkpoint.json"):
        assert (out / name).is_file(), name
    summary = json.loads((out / "summary.json").read_text())
    assert summary["seed"] == 4 and summary["iterations"] == 20
    assert summary["per_agent"][0]["final_mean"] == result.agents[0].final_mean
    best = ncp.load_circuit(str(out / "best.ncp"))
    np.testing.assert_array_equal(best.parameters, result.best_circuit.parameters)
    # Resuming the finished run gives the same result; starting over in it is refused.
    again = ncp.train("mountaincar-gym", agents=2, iterations=20, seed=4, out=out, resume=True,
                      overrides=SMALL)
    assert [a.final_mean for a in again.agents] == [a.final_mean for a in result.agents]
    with pytest.raises(ncp.Error, match="holds another run"):
        ncp.train("mountaincar-gym", agents=2, iterations=20, seed=4, out=out, overrides=SMALL)
    with pytest.raises(ncp.Error, match="resume=True needs out"):
        ncp.train("mountaincar-gym", resume=True)


def test_resume_without_a_task_continues_the_run_from_its_record_and_extends_it(tmp_path):
    out = tmp_path / "run"
    ncp.train("mountaincar-gym", agents=2, iterations=20, seed=4, out=out, overrides=SMALL,
              method="paper")
    # Everything from run.json: task, circuit, seed, agents, settings; more iterations extend.
    extended = ncp.train(out=out, resume=True, iterations=40)
    straight = ncp.train("mountaincar-gym", agents=2, iterations=40, seed=4, overrides=SMALL,
                         method="paper")
    assert [a.iterations for a in extended.agents] == [40, 40]
    for a, b in zip(extended.agents, straight.agents):
        np.testing.assert_array_equal(a.circuit.parameters, b.circuit.parameters)
        assert a.final_mean == b.final_mean
    assert (out / "summary-2-agents-20-iterations.json").is_file()
    # The run's own settings and seed are checked, not replaced.
    with pytest.raises(ncp.Error, match="seed"):
        ncp.train(out=out, resume=True, seed=5)
    with pytest.raises(ncp.Error, match="own circuit"):
        ncp.train(circuit="tw", out=out, resume=True)
    with pytest.raises(ncp.Error, match="a task is needed"):
        ncp.train(out=out)
    with pytest.raises(ncp.Error, match="run.json"):
        ncp.train(out=tmp_path / "nothing", resume=True)


def test_stop_when_solved_ends_an_agent_that_already_solves(tmp_path):
    result = ncp.train("mountaincar-gym", "trained", agents=1, iterations=40, stop_when_solved=True,
                       overrides={"search.eval_interval": 5, "success.episodes": 10,
                                  "search.symmetry_breaking": False})
    agent = result.agents[0]
    assert agent.stopped_solved and agent.success and agent.iterations == 0
    with pytest.raises(ncp.Error, match="needs method"):
        ncp.train("mountaincar-gym", method="paper", stop_when_solved=True)


def test_method_chooses_the_search_and_the_summary_says_which(tmp_path):
    for method in ("paper", "restarts"):
        out = tmp_path / method
        result = ncp.train("mountaincar-gym", agents=1, iterations=10, out=out, overrides=SMALL,
                           method=method)
        summary = json.loads((out / "summary.json").read_text())
        assert summary["method"] == method
        assert result.agents[0].restarts == 0
    with pytest.raises(ncp.Error, match="'search.method' must be \"paper\" or \"restarts\""):
        ncp.train("mountaincar-gym", method="annealing")


def test_an_agent_in_a_known_trap_says_which_after_the_task_is_gone():
    # A tolerance so wide that every unsolved agent is "in" mountain car's do-nothing trap.
    result = ncp.train("mountaincar-gym", agents=1, iterations=2,
                       overrides=dict(SMALL, **{"success.trap[0].tolerance": 1e9}))
    import gc
    gc.collect()  # the Task that train() loaded is gone; the result must not point into it
    assert not result.agents[0].success
    assert result.agents[0].trap.startswith("the do-nothing optimum")
    assert result.final_return is None and result.average_over_training is None


def test_progress_returning_false_stops_with_a_consistent_checkpoint(tmp_path):
    out = tmp_path / "run"

    def progress(p):
        return p.iteration < 3

    stopped = ncp.train("mountaincar-gym", agents=1, iterations=30, seed=1, out=out,
                        overrides=SMALL, progress=progress)
    assert stopped.interrupted and stopped.agents[0].iterations == 3
    resumed = ncp.train("mountaincar-gym", agents=1, iterations=30, seed=1, out=out, resume=True,
                        overrides=SMALL)
    straight = ncp.train("mountaincar-gym", agents=1, iterations=30, seed=1, overrides=SMALL)
    np.testing.assert_array_equal(resumed.agents[0].circuit.parameters,
                                  straight.agents[0].circuit.parameters)


def test_an_exception_in_the_progress_callback_propagates():
    def progress(p):
        if p.iteration == 2:
            raise KeyError("enough")

    with pytest.raises(KeyError, match="enough"):
        ncp.train("mountaincar-gym", agents=2, iterations=50, seed=1, overrides=SMALL,
                  progress=progress)


def test_the_gil_is_released_while_cpp_rollouts_run():
    ticks = []
    done = threading.Event()

    def tick():
        while not done.is_set():
            ticks.append(time.monotonic())
            time.sleep(0.005)

    thread = threading.Thread(target=tick)
    thread.start()
    try:
        start = time.monotonic()
        # Long enough (about 0.4 s on a quiet machine) for many 5 ms ticks.
        ncp.train("mountaincar-gym", agents=2, iterations=1500, seed=3, overrides=SMALL)
        end = time.monotonic()
    finally:
        done.set()
        thread.join()
    during = [t for t in ticks if start < t < end]
    # The Python thread kept ticking during training (with the GIL held it could not at all).
    assert len(during) >= 3, f"{len(during)} ticks in {end - start:.3f} s of training"


def test_the_progress_callback_runs_one_call_at_a_time():
    # A callback that releases the GIL (sleep, print, I/O) let another worker's call start:
    # a counter inside measured 2 calls at once before the callback was serialised.
    state = {"inside": 0, "most": 0, "calls": 0}
    lock = threading.Lock()

    def progress(p):
        with lock:
            state["inside"] += 1
            state["calls"] += 1
            state["most"] = max(state["most"], state["inside"])
        time.sleep(0.002)  # releases the GIL
        with lock:
            state["inside"] -= 1

    ncp.train("mountaincar-gym", agents=4, iterations=30, seed=5, threads=2,
              overrides=SMALL, progress=progress)
    assert state["calls"] >= 4 * 31
    assert state["most"] == 1


def test_bad_options_raise_ncp_errors():
    with pytest.raises(ncp.Error, match="agents must be at least 0"):
        ncp.train("mountaincar-gym", agents=-1, iterations=1, overrides=SMALL)
    with pytest.raises(ncp.Error, match="iterations must be at least 0"):
        ncp.train("mountaincar-gym", iterations=-5, overrides=SMALL)
    with pytest.raises(ncp.Error, match="objective.filter \\(k = 9\\) cannot exceed"):
        ncp.train("mountaincar-gym", iterations=1, overrides=dict(SMALL, **{"objective.filter": 9}))
    with pytest.raises(ncp.Error, match="threads must be at least 0"):
        ncp.train("mountaincar-gym", threads=-2)
    with pytest.raises(ncp.Error, match="the circuit has no neuron 'AVM'"):
        c = ncp.Circuit()
        c.add_neuron("PLM", role="sensory")
        ncp.train("mountaincar-gym", c, iterations=1, overrides=SMALL)
    with pytest.raises(ncp.Error, match="the task needs 4 sensory and 2 motor neurons, the "
                                        "circuit has 1 and 0"):
        c = ncp.Circuit()
        c.add_neuron("X", role="sensory")
        ncp.train("mountaincar-gym", c, iterations=1, overrides=SMALL)


def interrupted_after(seconds, run):
    """Runs run() while a SIGINT arrives after `seconds`; it must raise KeyboardInterrupt."""
    timer = threading.Timer(seconds, os.kill, (os.getpid(), signal.SIGINT))
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            run()
    finally:
        timer.cancel()


def test_ctrl_c_stops_agents_that_share_batches(tmp_path):
    # Parking's estimates are one rollout: with more agents than threads their rollouts share
    # SIMD batches and every agent runs on a thread of its own (agent 0 on this one, so that
    # Ctrl-C is still seen).
    out = tmp_path / "run"
    interrupted_after(1.5, lambda: ncp.train("parking", agents=4, iterations=100000, threads=2,
                                             seed=3, out=out))
    for agent in range(4):
        checkpoint = json.loads((out / f"agent-{agent:02}" / "checkpoint.json").read_text())
        assert 0 < checkpoint["iteration"] < 100000


def test_ctrl_c_stops_training_with_a_consistent_checkpoint(tmp_path):
    out = tmp_path / "run"
    interrupted_after(0.3, lambda: ncp.train("mountaincar-gym", agents=2, iterations=100000,
                                             seed=2, out=out, overrides=SMALL))
    checkpoint = json.loads((out / "agent-00" / "checkpoint.json").read_text())
    assert 0 < checkpoint["iteration"] < 100000
    resumed = ncp.train("mountaincar-gym", agents=2, iterations=100000, seed=2, out=out,
                        resume=True, overrides=SMALL, progress=lambda p: False)
    assert resumed.interrupted
    assert resumed.agents[0].iterations >= checkpoint["iteration"]
