"""Circuits from Python: the TW preset, a wiring built in code, parameters as numpy arrays.

    PYTHONPATH=build/python /usr/bin/python3 examples/python/circuit_basics.py [OUT_DIR]
"""

import pathlib
import sys
import tempfile

import numpy as np

import ncp

tw = ncp.tw_circuit()
print(tw)
for synapse in tw.synapses[:3]:
    print(" ", tw.neuron_names[synapse.source], "->", tw.neuron_names[synapse.target],
          synapse.kind, synapse.weight)

# A three-neuron reflex: sensory -> inter -> motor, plus a gap junction.
reflex = ncp.Circuit()
reflex.name = "reflex"
reflex.add_neuron("touch", role="sensory")
reflex.add_neuron("relay", role="inter", cm=0.1)
reflex.add_neuron("muscle", role="motor")
reflex.add_synapse("touch", "relay", kind="excitatory", weight=1.2, sigma=0.2)
reflex.add_synapse("relay", "muscle", kind="inhibitory", weight=0.8)
reflex.add_gap_junction("relay", "muscle", weight=0.1)

# Every parameter as one vector (the trainer's view) with its kinds and bounds...
theta = reflex.parameters
lower, upper = reflex.parameter_bounds
print(list(zip(reflex.parameter_kinds, theta)))
reflex.parameters = np.random.default_rng(0).uniform(lower, upper)
# ... or per kind.
reflex.cm = [0.05, 0.2, 0.05]
print("weights", reflex.weight, "cm", reflex.cm)

out = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else tempfile.mkdtemp())
reflex.save(out / "reflex.ncp")
again = ncp.load_circuit(str(out / "reflex.ncp"))
assert again == reflex
print("saved and reloaded", out / "reflex.ncp")
print(again.to_ncp())
