#include "observation_csv.h"

#include <errno.h>
#include <stdlib.h>
#include <string.h>

/* Parses comma-separated floats; returns how many were read, or -1 if a field is not a
   number. Reads at most `count` + 1 fields, so that one too many is detected. */
static int parse_fields(char *text, float *obs, int count) {
  int n = 0;
  char *cursor = text;
  for (;;) {
    char *end;
    float value;
    errno = 0;
    value = strtof(cursor, &end);
    if (end == cursor || errno == ERANGE) return -1;
    while (*end == ' ' || *end == '\t' || *end == '\r' || *end == '\n') ++end;
    if (n < count) obs[n] = value;
    ++n;
    if (*end == '\0' || n > count) return n;
    if (*end != ',') return -1;
    cursor = end + 1;
  }
}

static int blank(const char *text) {
  return text[strspn(text, " \t\r\n")] == '\0';
}

int read_observation_row(FILE *in, float *obs, int count, long *line) {
  char text[4096];
  while (fgets(text, sizeof text, in)) {
    int n;
    ++*line;
    if (strchr(text, '\n') == NULL && !feof(in)) {
      fprintf(stderr, "line %ld: longer than %d characters\n", *line, (int)sizeof text - 1);
      return -1;
    }
    if (blank(text)) continue;
    n = parse_fields(text, obs, count);
    if (n < 0 && *line == 1) continue; /* a header */
    if (n < 0) {
      fprintf(stderr, "line %ld: not a row of numbers\n", *line);
      return -1;
    }
    if (n != count) {
      fprintf(stderr, "line %ld: expected %d values (the observation size), got %s%d\n", *line,
              count, n > count ? "more than " : "", n > count ? count : n);
      return -1;
    }
    return 1;
  }
  return 0;
}
