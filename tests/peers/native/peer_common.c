/* The native peers' shared part (see peer_common.h). */
#include "peer_common.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

enum { MAX_TOPICS = 32, MAX_STATES = 20000, MAX_OUTCOMES = 2000 };

typedef struct {
  uint32_t run, trial, step;
  uint16_t cells[2];
} State;

typedef struct {
  uint32_t run, trial, steps;
  char outcome[16];
  uint16_t final_cells[2];
} Outcome;

struct PeerSummary {
  const char *topics[MAX_TOPICS];
  unsigned counts[MAX_TOPICS];
  size_t n_topics;
  State *states;
  size_t n_states;
  Outcome *outcomes;
  size_t n_outcomes;
  char *experiment, *parameters;
  char **rows;
  uint32_t n_rows;
  int red, blue;
  bool beliefs_ok;
  uint32_t markers;
};

static void *checked(void *p) {
  if (!p) {
    fputs("peer: out of memory\n", stderr);
    exit(2);
  }
  return p;
}

static char *copy(const char *s) { return strcpy(checked(malloc(strlen(s ? s : "") + 1)), s ? s : ""); }

bool peer_parse_args(int argc, char **argv, PeerArgs *a) {
  *a = (PeerArgs){.observe = true, .trials = 0, .timeout_s = 60.0, .seat = "white", .path = "UULLD"};
  if (argc < 2 || (strcmp(argv[1], "observe") != 0 && strcmp(argv[1], "seat") != 0)) {
    fprintf(stderr, "usage: %s observe|seat [--trials N] [--timeout S] [--seat S] [--path P]\n", argv[0]);
    return false;
  }
  a->observe = strcmp(argv[1], "observe") == 0;
  for (int i = 2; i + 1 < argc; i += 2) {
    const char *flag = argv[i], *value = argv[i + 1];
    char *end = NULL;
    if (strcmp(flag, "--trials") == 0) a->trials = (unsigned)strtoul(value, &end, 10);
    else if (strcmp(flag, "--timeout") == 0) a->timeout_s = strtod(value, &end);
    else if (strcmp(flag, "--seat") == 0) a->seat = value;
    else if (strcmp(flag, "--path") == 0) a->path = value;
    else {
      fprintf(stderr, "peer: unknown option %s\n", flag);
      return false;
    }
    if (end && *end) {
      fprintf(stderr, "peer: %s %s: not a number\n", flag, value);
      return false;
    }
  }
  if ((argc % 2) != 0) {
    fprintf(stderr, "peer: option %s has no value\n", argv[argc - 1]);
    return false;
  }
  return true;
}

uint8_t peer_move_at(const char *path, uint32_t step) {
  static const char letters[] = "UDLRW";
  if (step == 0 || step > strlen(path)) return 5;
  const char *at = strchr(letters, path[step - 1]);
  return at ? (uint8_t)(at - letters + 1) : 5;
}

PeerSummary *peer_summary_new(void) {
  PeerSummary *s = checked(calloc(1, sizeof *s));
  s->states = checked(calloc(MAX_STATES, sizeof *s->states));
  s->outcomes = checked(calloc(MAX_OUTCOMES, sizeof *s->outcomes));
  s->red = s->blue = -1;
  s->beliefs_ok = true;
  return s;
}

void peer_summary_free(PeerSummary *s) {
  for (uint32_t i = 0; i < s->n_rows; i++) free(s->rows[i]);
  free(s->rows);
  free(s->experiment);
  free(s->parameters);
  free(s->states);
  free(s->outcomes);
  free(s);
}

void peer_count_topic(PeerSummary *s, const char *topic, unsigned n) {
  for (size_t i = 0; i < s->n_topics; i++) {
    if (strcmp(s->topics[i], topic) == 0) {
      s->counts[i] += n;
      return;
    }
  }
  if (s->n_topics < MAX_TOPICS) {
    s->topics[s->n_topics] = topic;
    s->counts[s->n_topics++] = n;
  }
}

void peer_add_state(PeerSummary *s, uint32_t run, uint32_t trial, uint32_t step, uint16_t white, uint16_t grey) {
  if (s->n_states < MAX_STATES) s->states[s->n_states++] = (State){run, trial, step, {white, grey}};
}

void peer_add_outcome(PeerSummary *s, uint32_t run, uint32_t trial, const char *outcome, uint32_t steps,
                      const uint16_t final_cells[2]) {
  if (s->n_outcomes >= MAX_OUTCOMES) return;
  Outcome *o = &s->outcomes[s->n_outcomes++];
  *o = (Outcome){.run = run, .trial = trial, .steps = steps, .final_cells = {final_cells[0], final_cells[1]}};
  snprintf(o->outcome, sizeof o->outcome, "%s", outcome ? outcome : "");
}

unsigned peer_outcomes(const PeerSummary *s) { return (unsigned)s->n_outcomes; }

void peer_set_layout(PeerSummary *s, const char *experiment, const char *const *rows, uint32_t n_rows, uint16_t red,
                     uint16_t blue) {
  for (uint32_t i = 0; i < s->n_rows; i++) free(s->rows[i]);
  free(s->rows);
  free(s->experiment);
  s->experiment = copy(experiment);
  s->rows = checked(calloc(n_rows + 1, sizeof *s->rows));
  for (uint32_t i = 0; i < n_rows; i++) s->rows[i] = copy(rows[i]);
  s->n_rows = n_rows;
  s->red = red;
  s->blue = blue;
}

void peer_check_beliefs(PeerSummary *s, const double belief[4], uint32_t n_allowed, uint32_t n_values) {
  double sum = belief[0] + belief[1] + belief[2] + belief[3];
  if (fabs(sum - 1.0) >= 1e-9 || n_allowed != n_values) s->beliefs_ok = false;
}

void peer_set_markers(PeerSummary *s, uint32_t n) { s->markers = n; }

void peer_set_parameters(PeerSummary *s, const char *json) {
  free(s->parameters);
  s->parameters = copy(json);
}

static void json_string(FILE *out, const char *text) {
  fputc('"', out);
  for (const unsigned char *c = (const unsigned char *)text; *c; c++) {
    if (*c == '"' || *c == '\\') fprintf(out, "\\%c", *c);
    else if (*c < 0x20) fprintf(out, "\\u%04x", *c);
    else fputc(*c, out);
  }
  fputc('"', out);
}

/* One seat's cells over a trial: its states in step order, then the final cell. */
static void json_path(FILE *out, const PeerSummary *s, const Outcome *o, int seat) {
  fputc('"', out);
  for (uint32_t step = 1; step <= o->steps; step++) {
    for (size_t i = 0; i < s->n_states; i++) {
      const State *st = &s->states[i];
      if (st->run == o->run && st->trial == o->trial && st->step == step) {
        fprintf(out, "%u-", st->cells[seat]);
        break;
      }
    }
  }
  fprintf(out, "%u\"", o->final_cells[seat]);
}

static void json_outcomes(FILE *out, const PeerSummary *s, bool with_paths) {
  fputc('[', out);
  for (size_t i = 0; i < s->n_outcomes; i++) {
    const Outcome *o = &s->outcomes[i];
    fprintf(out, "%s{\"run\": %u, \"trial\": %u, \"outcome\": ", i ? ", " : "", o->run, o->trial);
    json_string(out, o->outcome);
    fprintf(out, ", \"steps\": %u, \"final_cells\": [%u, %u]", o->steps, o->final_cells[0], o->final_cells[1]);
    if (with_paths) {
      fputs(", \"paths\": [", out);
      json_path(out, s, o, 0);
      fputs(", ", out);
      json_path(out, s, o, 1);
      fputc(']', out);
    }
    fputc('}', out);
  }
  fputc(']', out);
}

void peer_print_observed(const PeerSummary *s, FILE *out) {
  fputs("{\"counts\": {", out);
  for (size_t i = 0; i < s->n_topics; i++) {
    fputs(i ? ", " : "", out);
    json_string(out, s->topics[i]);
    fprintf(out, ": %u", s->counts[i]);
  }
  fputs("}, \"outcomes\": ", out);
  json_outcomes(out, s, true);
  fputs(", \"layout\": ", out);
  if (s->experiment) {
    fputs("{\"experiment\": ", out);
    json_string(out, s->experiment);
    fputs(", \"rows\": [", out);
    for (uint32_t i = 0; i < s->n_rows; i++) {
      fputs(i ? ", " : "", out);
      json_string(out, s->rows[i]);
    }
    fprintf(out, "], \"red\": %d, \"blue\": %d}", s->red, s->blue);
  } else {
    fputs("null", out);
  }
  fprintf(out, ", \"beliefs_ok\": %s, \"markers\": %u, \"parameters\": ", s->beliefs_ok ? "true" : "false", s->markers);
  /* The world publishes its parameters as JSON text: kept as text here, parsed by the test. */
  if (s->parameters) json_string(out, s->parameters);
  else fputs("null", out);
  fputs("}\n", out);
}

void peer_print_outcomes(const PeerSummary *s, FILE *out) {
  fputs("{\"outcomes\": ", out);
  json_outcomes(out, s, false);
  fputs("}\n", out);
}
