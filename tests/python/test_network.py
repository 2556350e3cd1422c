"""Baseline networks from Python (issue #18): ncp.Network, ncp.train(policy=...), and the
network files that ncp.evaluate, ncp.trace and ncp.load_policy read."""

import json

import numpy as np
import pytest

import ncp

SMALL = {"horizon": 150, "objective.rollouts": 6, "objective.filter": 3,
         "search.eval_interval": 10, "search.eval_episodes": 4, "search.stall_limit": 5,
         "success.episodes": 8}


def test_a_network_is_built_named_and_saved(tmp_path):
    net = ncp.Network("mlp:3", 2, 1)
    assert (net.spec, net.inputs, net.outputs) == ("mlp:3", 2, 1)
    assert len(net.parameters) == 3 * 2 + 3 + 3 + 1
    assert net.parameter_names[0] == "layer1.w[0,0]" and net.parameter_names[-1] == "out.b[0]"
    net.parameters = np.linspace(-1, 1, len(net.parameters))
    path = tmp_path / "net.json"
    net.save(path)
    back = ncp.load_policy(path)
    assert isinstance(back, ncp.Network)
    np.testing.assert_array_equal(back.parameters, net.parameters)
    assert isinstance(ncp.load_policy("tw"), ncp.Circuit)
    with pytest.raises(ncp.Error, match="mlp:0"):
        ncp.Network("mlp:0", 2, 1)
    with pytest.raises(ncp.Error, match="expected 13 values"):
        net.parameters = [0.0]


def test_train_a_network_and_evaluate_its_file(tmp_path):
    out = tmp_path / "run"
    result = ncp.train("mountaincar-gym", policy="lstm:2", agents=2, iterations=20, seed=3,
                       out=out, overrides=SMALL)
    best = result.best_policy
    assert isinstance(best, ncp.Network) and best.spec == "lstm:2"
    summary = json.loads((out / "summary.json").read_text())
    assert summary["policy"] == "lstm:2"
    agent = summary["per_agent"][result.best_agent]
    saved = ncp.load_policy(out / "best.json")
    np.testing.assert_array_equal(saved.parameters, best.parameters)
    # The file repeats the agent's final evaluation, through the path as through the object.
    for policy in (saved, out / "best.json"):
        again = ncp.evaluate("mountaincar-gym", policy, episodes=agent["final_episodes"],
                             seed=agent["final_seed"], overrides=SMALL)
        assert again.mean == agent["final_mean"]
    trace = ncp.trace("mountaincar-gym", saved, overrides=SMALL)
    assert trace["potentials"].shape[1] == 4  # an lstm:2 records h and c
    with pytest.raises(ncp.Error, match="trains a new network"):
        ncp.train("mountaincar-gym", "tw", policy="mlp:4")
    with pytest.raises(ncp.Error, match="expected a circuit"):
        result.agents[0].circuit
