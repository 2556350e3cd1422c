/* The exported policy this example is built with. CMakeLists.txt passes NCP_POLICY (the
   --name given to `ncp export`), NCP_POLICY_MACRO (the same in upper case) and
   NCP_POLICY_HEADER; these aliases let the example work with any exported name. In your own
   code, call the exported functions by their names (e.g. mountaincar_gym_step) directly.
   The example builds against an exported circuit or network: POLICY_IS_NETWORK tells them
   apart (a network's header defines NAME_WEIGHTS, a circuit's does not; an undefined macro
   is 0 in #if). */
#ifndef POLICY_H
#define POLICY_H

#include NCP_POLICY_HEADER

#define POLICY_PASTE(a, b) a##b
#define POLICY_SYMBOL(a, b) POLICY_PASTE(a, b)

#define policy_state POLICY_SYMBOL(NCP_POLICY, _state)
#define policy_init POLICY_SYMBOL(NCP_POLICY, _init)
#define policy_reset POLICY_SYMBOL(NCP_POLICY, _reset)
#define policy_warmup POLICY_SYMBOL(NCP_POLICY, _warmup)
#define policy_step POLICY_SYMBOL(NCP_POLICY, _step)
#define policy_neuron_names POLICY_SYMBOL(NCP_POLICY, _neuron_names)
#define POLICY_NEURONS POLICY_SYMBOL(NCP_POLICY_MACRO, _NEURONS)
#define POLICY_OBSERVATIONS POLICY_SYMBOL(NCP_POLICY_MACRO, _OBSERVATIONS)
#define POLICY_ACTIONS POLICY_SYMBOL(NCP_POLICY_MACRO, _ACTIONS)
#define POLICY_WARMUP_STEP POLICY_SYMBOL(NCP_POLICY_MACRO, _WARMUP_STEP)
#define POLICY_WEIGHTS POLICY_SYMBOL(NCP_POLICY_MACRO, _WEIGHTS)
#define POLICY_LSTM_UNITS POLICY_SYMBOL(NCP_POLICY_MACRO, _HIDDEN)
/* What --potentials writes (the columns of `ncp trace`): a circuit's potentials, state->v; an
   MLP's hidden activations, state->a; an LSTM's outputs state->h, then its cells state->c. */
#if POLICY_WEIGHTS > 0
#define POLICY_IS_NETWORK 1
#if POLICY_LSTM_UNITS > 0
#define POLICY_UNITS POLICY_LSTM_UNITS
#define POLICY_UNIT_VALUES(state) ((state)->h)
#define POLICY_CELLS POLICY_LSTM_UNITS
#define POLICY_CELL_VALUES(state) ((state)->c)
#else
#define POLICY_UNITS POLICY_SYMBOL(NCP_POLICY_MACRO, _ACTIVATIONS)
#define POLICY_UNIT_VALUES(state) ((state)->a)
#endif
#else
#define POLICY_IS_NETWORK 0
#define POLICY_UNITS POLICY_NEURONS
#define POLICY_UNIT_VALUES(state) ((state)->v)
#endif

#endif
