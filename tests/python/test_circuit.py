"""Circuits: the TW preset, files, wiring built in code, parameters as numpy arrays."""

import copy

import numpy as np
import pytest

import ncp


def test_tw_preset_has_the_papers_wiring():
    c = ncp.tw_circuit()
    assert c.name == "tw"
    assert c.neuron_names == ["PVD", "PLM", "AVA", "AVD", "PVC", "AVB", "AVM", "ALM", "DVA",
                              "FWD", "REV"]
    assert len(c) == 11 and len(c.synapses) == 28
    kinds = [s.kind for s in c.synapses]
    assert kinds.count("gap_junction") == 2
    assert [c.neuron_names[i] for i in c.neurons_with_role("motor")] == ["FWD", "REV"]
    assert c.find("AVA") == 2 and c.find("XYZ") is None


def test_reference_bnn_loads_with_tw_names(reference):
    c = ncp.load_circuit(reference("mountaincar_gym_tw_optimized.bnn"))
    assert c.neuron_names == ncp.tw_circuit().neuron_names
    assert c.parameters.shape == (87,)
    assert not np.array_equal(c.parameters, ncp.tw_circuit().parameters)


def build_small():
    c = ncp.Circuit()
    c.name = "small"
    s = c.add_neuron("S", role="sensory")
    a = c.add_neuron("A", cm=0.1, gleak=0.5, vleak=-60.0)
    m = c.add_neuron("M", role="motor")
    c.add_synapse(s, "A", kind="excitatory", weight=1.5, sigma=0.2)
    c.add_synapse("A", m, kind="inhibitory", weight=0.7)
    c.add_gap_junction("A", "M", weight=0.3)
    return c


def test_build_a_wiring_in_code():
    c = build_small()
    assert [n.role for n in c.neurons] == ["sensory", "inter", "motor"]
    assert [(s.source, s.target, s.kind) for s in c.synapses] == [
        (0, 1, "excitatory"), (1, 2, "inhibitory"), (1, 2, "gap_junction")]
    np.testing.assert_array_equal(c.weight, [1.5, 0.7, 0.3])
    np.testing.assert_array_equal(c.cm, [0.05, 0.1, 0.05])
    # weight+sigma per chemical synapse, weight per gap junction, then vleak, gleak, cm per neuron
    assert c.parameter_kinds == ["w", "sigma", "w", "sigma", "w"] + ["vleak", "gleak", "cm"] * 3
    lower, upper = c.parameter_bounds
    assert lower.shape == upper.shape == (14,) and np.all(lower < upper)


@pytest.mark.parametrize("build, message", [
    (lambda c: c.add_neuron("A"), "duplicate neuron name 'A'"),
    (lambda c: c.add_neuron("B", role="boss"), "unknown neuron role 'boss'"),
    (lambda c: c.add_synapse("A", "Q"), "unknown neuron 'Q'"),
    (lambda c: c.add_synapse(0, 7), "neuron index 7 out of range"),
    (lambda c: c.add_synapse("A", "S"), "S is a sensory neuron"),
    (lambda c: c.add_synapse("S", "A", kind="gap"), "unknown synapse kind 'gap'"),
    (lambda c: c.add_gap_junction("M", "A"), "duplicate gap junction"),
    # Values no circuit file can hold (they used to be accepted and written as w=nan).
    (lambda c: c.add_synapse("S", "M", weight=float("nan")), "weight of synapse S -> M is nan"),
    (lambda c: c.add_synapse("S", "M", weight=float("inf")), "weight of synapse S -> M is inf"),
    (lambda c: c.add_synapse("S", "M", weight=-1.0), "weight of synapse S -> M is -1: it must"),
    (lambda c: c.add_synapse("S", "M", sigma=0.0), "sigma of synapse S -> M is 0"),
    (lambda c: c.add_gap_junction("S", "M", weight=float("-inf")), "weight of synapse S -> M"),
    (lambda c: c.add_neuron("B", cm=float("nan")), "cm of B is nan"),
    (lambda c: c.add_neuron("B", cm=-0.1), "cm of B is -0.1"),
    (lambda c: c.add_neuron("B", gleak=float("inf")), "gleak of B is inf"),
    (lambda c: c.add_neuron("B", vleak=float("nan")), "vleak of B is nan"),
    (lambda c: c.add_neuron("B", held_potential=float("nan")), "held potential nan of B"),
    # Names that circuit and trace files cannot carry.
    (lambda c: c.add_neuron("D,VA"), "neuron name 'D,VA' cannot be written"),
    (lambda c: c.add_neuron("two words"), "neuron name 'two words' cannot be written"),
])
def test_bad_wiring_raises_ncp_error(build, message):
    c = build_small()
    with pytest.raises(ncp.Error, match=message):
        build(c)
    assert issubclass(ncp.Error, ValueError)


def test_parameters_round_trip_through_numpy(tmp_path):
    c = ncp.tw_circuit()
    lower, upper = c.parameter_bounds
    theta = np.random.default_rng(5).uniform(lower, upper)
    c.parameters = theta
    np.testing.assert_array_equal(c.parameters, theta)
    assert c.first_out_of_bounds() is None
    # The per-kind views see the same numbers.
    kinds = np.array(c.parameter_kinds)
    np.testing.assert_array_equal(c.vleak, theta[kinds == "vleak"])
    np.testing.assert_array_equal(c.cm, theta[kinds == "cm"])
    # And so does a saved and reloaded copy (the .ncp text keeps every bit).
    path = tmp_path / "random.ncp"
    c.save(path)
    loaded = ncp.load_circuit(str(path))
    np.testing.assert_array_equal(loaded.parameters, theta)
    assert loaded == c
    assert ncp.Circuit.from_ncp(c.to_ncp()) == c


def test_per_kind_arrays_are_writable():
    c = ncp.tw_circuit()
    c.gleak = np.linspace(0.1, 2.0, 11)
    c.weight = np.full(28, 0.5)
    np.testing.assert_allclose(c.gleak, np.linspace(0.1, 2.0, 11))
    kinds = np.array(c.parameter_kinds)
    np.testing.assert_array_equal(c.parameters[kinds == "w"], np.full(28, 0.5))
    c.vleak = c.vleak - 5.0
    assert c.neurons[0].vleak == -75.0


def test_parameter_errors_name_the_problem():
    c = ncp.tw_circuit()
    with pytest.raises(ncp.Error, match="expected 87 values, got 3"):
        c.parameters = [1, 2, 3]
    bad = c.parameters
    bad[4] = np.nan
    with pytest.raises(ncp.Error, match="entry 4 is nan"):
        c.parameters = bad
    with pytest.raises(ncp.Error, match="Circuit.cm: expected 11 values"):
        c.cm = np.ones(3)
    with pytest.raises(ncp.Error, match="expected numbers"):
        c.cm = "fast"
    theta = c.parameters
    theta[0] = 7.0
    c.parameters = theta  # out-of-bounds values are allowed, and reported
    assert "outside [0, 3]" in c.first_out_of_bounds()


def test_copies_are_independent():
    c = ncp.tw_circuit()
    d = copy.deepcopy(c)
    d.cm = np.full(11, 0.2)
    assert c.cm[0] == 0.05 and d.cm[0] == 0.2
    assert c != d


def test_file_errors_are_ncp_errors(tmp_path):
    with pytest.raises(ncp.Error, match="no such circuit file or built-in circuit"):
        ncp.load_circuit(str(tmp_path / "missing.ncp"))
    bad = tmp_path / "bad.bnn"
    bad.write_text("size 2\nfrobnicate 1 2\n")
    with pytest.raises(ncp.Error, match="bad.bnn:2"):
        ncp.load_circuit(str(bad))


def test_projections_as_2d_arrays(reference, tmp_path):
    c = ncp.load_circuit(reference("halfcheetah_tw_optimized.bnn"))  # with its .projection
    assert c.input_projection.shape == (17, 2) and c.output_projection.shape == (2, 6)
    assert c.input_projection[0, 0] == -3.6470038953200667
    assert c.parameters.shape == (11 * 3 + 26 * 2 + 2 + 34 + 12,)
    assert c.parameter_kinds[-1] == "projection"
    plain = ncp.tw_circuit()
    assert plain.input_projection is None and plain.output_projection is None
    plain.output_projection = np.eye(2, 6)
    c.save(tmp_path / "c.ncp")
    back = ncp.load_circuit(tmp_path / "c.ncp")
    np.testing.assert_array_equal(back.input_projection, c.input_projection)
    with pytest.raises(ncp.Error, match="expected a 2-D array"):
        plain.input_projection = [1.0, 2.0]
    with pytest.raises(ncp.Error, match="outside"):
        plain.input_projection = np.full((2, 2), np.nan)
    plain.input_projection = None
    assert plain.input_projection is None


def test_the_release_cheetah_runs_forward_from_python(reference):
    result = ncp.evaluate("halfcheetah", reference("halfcheetah_tw_optimized.bnn"), episodes=3,
                          seed=1)
    assert result.mean > 2500


def test_wiring_generators_match_the_cli(cli, tmp_path):
    import subprocess
    subprocess.run([cli, "circuit", "generate", "auto", "--units", "19", "--motor", "2",
                    "--seed", "3", "--out", str(tmp_path / "a.ncp")], check=True,
                   capture_output=True)
    assert ncp.generate_auto_ncp(units=19, motor=2, seed=3) == ncp.load_circuit(tmp_path / "a.ncp")
    random = ncp.generate_random_circuit(seed=2)
    assert len(random) == 11 and len(random.synapses) == 28
    assert random.neuron_names == ncp.tw_circuit().neuron_names
    assert ncp.generate_random_circuit(seed=2) == random
    assert ncp.generate_ncp(sensory=6, inter=5, command=3, motor=2, generic_names=True
                            ).neuron_names[:2] == ["S0", "S1"]
    full = ncp.generate_full_circuit(seed=1)
    assert len(full.synapses) == 7 * 10  # 7 non-sensory neurons, each from the 10 others
    with pytest.raises(ncp.Error, match="fan-out"):
        ncp.generate_ncp(inter=3, sensory_fanout=4)
