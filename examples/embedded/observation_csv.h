/* Reads observation rows from CSV text (one row per control step), as `ncp simulate` does:
   an optional non-numeric header line, then rows of exactly `count` numbers. */
#ifndef OBSERVATION_CSV_H
#define OBSERVATION_CSV_H

#include <stdio.h>

/* Reads the next row into obs[count]. Returns 1 for a row, 0 at the end of the input, and
   -1 (after printing "LINE: what is wrong" to stderr) for a malformed row. `line` counts
   the lines read so far and must start at 0. */
int read_observation_row(FILE *in, float *obs, int count, long *line);

#endif
