/* Measures the time of each step of an exported policy on this machine: runs STEPS steps,
   cycling through the observation rows of stdin (reset and warm-up before each pass, not
   timed), and prints the distribution of single-step times.

   usage: step_timing STEPS < obs.csv

   For a count of instructions that does not depend on the machine's load:
     valgrind --tool=callgrind --toggle-collect=NAME_step ./step_timing 10000 < obs.csv
   and divide the reported Ir by STEPS. */
#define _POSIX_C_SOURCE 200809L

#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "observation_csv.h"
#include "policy.h"

/* Reads every observation row; returns the number of rows, 0 on error. */
static long read_all(float **rows) {
  long line = 0, count = 0, capacity = 0;
  float obs[POLICY_OBSERVATIONS];
  int status, i;
  *rows = NULL;
  while ((status = read_observation_row(stdin, obs, POLICY_OBSERVATIONS, &line)) == 1) {
    if (count == capacity) {
      float *bigger;
      capacity = capacity ? 2 * capacity : 1024;
      bigger = realloc(*rows, (size_t)capacity * POLICY_OBSERVATIONS * sizeof(float));
      if (!bigger) return 0;
      *rows = bigger;
    }
    for (i = 0; i < POLICY_OBSERVATIONS; ++i) (*rows)[count * POLICY_OBSERVATIONS + i] = obs[i];
    ++count;
  }
  return status < 0 ? 0 : count;
}

static long elapsed_ns(const struct timespec *a, const struct timespec *b) {
  return (long)(b->tv_sec - a->tv_sec) * 1000000000L + (b->tv_nsec - a->tv_nsec);
}

static int compare_long(const void *a, const void *b) {
  const long x = *(const long *)a, y = *(const long *)b;
  return (x > y) - (x < y);
}

int main(int argc, char **argv) {
  policy_state state;
  float action[POLICY_ACTIONS];
  float *rows;
  long *times, steps, count, s, row = 0;
  double total = 0;
  char *end;

  if (argc != 2 || (steps = strtol(argv[1], &end, 10)) <= 0 || *end != '\0') {
    fprintf(stderr, "usage: step_timing STEPS < obs.csv\n");
    return 2;
  }
  count = read_all(&rows);
  if (count == 0) {
    fprintf(stderr, "step_timing: no observation rows on stdin\n");
    return 1;
  }
  times = malloc((size_t)steps * sizeof(long));
  if (!times) return 1;
  policy_init(&state);
  for (s = 0; s < steps; ++s) {
    struct timespec t0, t1;
    const float *obs = rows + row * POLICY_OBSERVATIONS;
    if (row == 0) {
      policy_reset(&state);
#if POLICY_WARMUP_STEP
      policy_warmup(&state, obs);
#endif
    }
    clock_gettime(CLOCK_MONOTONIC, &t0);
    policy_step(&state, obs, action);
    clock_gettime(CLOCK_MONOTONIC, &t1);
    times[s] = elapsed_ns(&t0, &t1);
    total += (double)times[s];
    row = (row + 1) % count;
  }
  qsort(times, (size_t)steps, sizeof(long), compare_long);
  printf("steps %ld (rows %ld): mean %.0f ns, p50 %ld ns, p99 %ld ns, p99.9 %ld ns, max %ld ns\n",
         steps, count, total / (double)steps, times[steps / 2], times[steps * 99 / 100],
         times[steps * 999 / 1000], times[steps - 1]);
  free(times);
  free(rows);
  return 0;
}
