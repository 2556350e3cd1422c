/* The exported policy this example is built with. CMakeLists.txt passes NCP_POLICY (the
   --name given to `ncp export`), NCP_POLICY_MACRO (the same in upper case) and
   NCP_POLICY_HEADER; these aliases let the example work with any exported name. In your own
   code, call the exported functions by their names (e.g. mountaincar_gym_step) directly. */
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

#endif
