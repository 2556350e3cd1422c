/* A fixed-rate control loop around an exported circuit or network policy. Each period it reads one
   observation (a CSV row on stdin; on a robot: the sensors), computes the action and writes
   it (a CSV row on stdout; on a robot: the actuators), then sleeps until the next period.

   usage: controller [--rate HZ] [--no-warmup] [--potentials]
     --rate HZ      steps per second (absolute deadlines); 0, the default, steps as fast as
                    rows arrive
     --no-warmup    skip the task's warm-up step (as `ncp simulate --no-warmup`; a network
                    has none)
     --potentials   also write every neuron's potential (the columns of `ncp simulate`); for a
                    network its hidden activations (the unit columns of `ncp trace`)

   Output: "step,action0,...[,NEURON...]" ("...[,unit0...]" for a network), one row per
   observation row. */
#define _POSIX_C_SOURCE 200809L

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "observation_csv.h"
#include "policy.h"

struct options {
  double rate;
  int warmup;
  int potentials;
};

static int parse_options(int argc, char **argv, struct options *o) {
  int i;
  o->rate = 0;
  o->warmup = 1;
  o->potentials = 0;
  for (i = 1; i < argc; ++i) {
    if (strcmp(argv[i], "--rate") == 0 && i + 1 < argc) {
      char *end;
      o->rate = strtod(argv[++i], &end);
      if (*end != '\0' || !(o->rate >= 0)) {
        fprintf(stderr, "controller: --rate must be a number of steps per second >= 0\n");
        return -1;
      }
    } else if (strcmp(argv[i], "--no-warmup") == 0) {
      o->warmup = 0;
    } else if (strcmp(argv[i], "--potentials") == 0) {
      o->potentials = 1;
    } else {
      fprintf(stderr, "usage: controller [--rate HZ] [--no-warmup] [--potentials] < obs.csv\n");
      return -1;
    }
  }
  return 0;
}

static void write_header(int potentials) {
  int i;
  printf("step");
  for (i = 0; i < POLICY_ACTIONS; ++i) printf(",action%d", i);
  if (potentials) {
    for (i = 0; i < POLICY_UNITS; ++i)
#if POLICY_IS_NETWORK
      printf(",unit%d", i);
#else
      printf(",%s", policy_neuron_names[i]);
#endif
#ifdef POLICY_CELLS
    for (i = 0; i < POLICY_CELLS; ++i) printf(",cell%d", i);
#endif
  }
  printf("\n");
}

/* %.9g prints a float so that it reads back exactly. */
static void write_row(long step, const float *action, const policy_state *state, int potentials) {
  int i;
  printf("%ld", step);
  for (i = 0; i < POLICY_ACTIONS; ++i) printf(",%.9g", (double)action[i]);
  if (potentials) {
    for (i = 0; i < POLICY_UNITS; ++i) printf(",%.9g", (double)POLICY_UNIT_VALUES(state)[i]);
#ifdef POLICY_CELLS
    for (i = 0; i < POLICY_CELLS; ++i) printf(",%.9g", (double)POLICY_CELL_VALUES(state)[i]);
#endif
  }
  printf("\n");
}

/* Sleeps until the deadline one period after the previous one; after an overrun the schedule
   restarts from now rather than bursting to catch up. Returns 1 for an overrun. */
static int wait_for_next_period(struct timespec *deadline, long period_ns) {
  struct timespec now;
  deadline->tv_nsec += period_ns;
  while (deadline->tv_nsec >= 1000000000L) {
    deadline->tv_nsec -= 1000000000L;
    ++deadline->tv_sec;
  }
  clock_gettime(CLOCK_MONOTONIC, &now);
  if (now.tv_sec > deadline->tv_sec ||
      (now.tv_sec == deadline->tv_sec && now.tv_nsec > deadline->tv_nsec)) {
    *deadline = now;
    return 1;
  }
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, deadline, NULL) != 0) {
  }
  return 0;
}

int main(int argc, char **argv) {
  struct options o;
  policy_state state; /* all the controller's mutable data, owned here */
  float obs[POLICY_OBSERVATIONS], action[POLICY_ACTIONS];
  struct timespec deadline;
  long line = 0, step = 0, overruns = 0, period_ns;
  int status;

  if (parse_options(argc, argv, &o) != 0) return 2;
  period_ns = o.rate > 0 ? (long)(1e9 / o.rate) : 0;
  policy_init(&state);
  policy_reset(&state);
#if !POLICY_IS_NETWORK
  if (!o.warmup) state.warmup_pending = 0;
#endif
  write_header(o.potentials);
  clock_gettime(CLOCK_MONOTONIC, &deadline);
  while ((status = read_observation_row(stdin, obs, POLICY_OBSERVATIONS, &line)) == 1) {
    policy_step(&state, obs, action); /* the first call also runs the warm-up */
    write_row(++step, action, &state, o.potentials);
    if (period_ns > 0) {
      fflush(stdout); /* deliver the action now, not when the buffer fills */
      overruns += wait_for_next_period(&deadline, period_ns);
    }
  }
  if (status < 0) return 1;
  if (fflush(stdout) != 0 || ferror(stdout)) {
    fprintf(stderr, "controller: write failed\n");
    return 1;
  }
  if (overruns > 0) fprintf(stderr, "controller: %ld of %ld periods overran\n", overruns, step);
  return 0;
}
