/* What the native peers share, whatever their DDS stack: the command line, the summary of what
 * was observed, and its JSON (the shape tests/peers/cyclone_peer.py prints). Plain C, so the
 * Cyclone (C) and Fast DDS (C++) peers both link it. */
#ifndef PEER_COMMON_H
#define PEER_COMMON_H

#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>

#ifdef __cplusplus
extern "C" {
#endif

typedef struct {
  bool observe;      /* observe, or seat */
  unsigned trials;   /* stop after this many outcomes */
  double timeout_s;  /* give up after this long */
  const char *seat;  /* seat mode: the seat taken */
  const char *path;  /* seat mode: one move letter (U D L R W) per step, then waits */
} PeerArgs;

typedef struct PeerSummary PeerSummary;

/* Parses `observe|seat [--trials N] [--timeout S] [--seat S] [--path P]`; prints why not. */
bool peer_parse_args(int argc, char **argv, PeerArgs *args);
/* The move code (1 up .. 5 wait) of `path` at 1-based `step`; a wait past its end. */
uint8_t peer_move_at(const char *path, uint32_t step);

PeerSummary *peer_summary_new(void);
void peer_summary_free(PeerSummary *s);
/* Adds `n` samples to the count of `topic` (0 registers it). */
void peer_count_topic(PeerSummary *s, const char *topic, unsigned n);
void peer_add_state(PeerSummary *s, uint32_t run, uint32_t trial, uint32_t step, uint16_t white, uint16_t grey);
void peer_add_outcome(PeerSummary *s, uint32_t run, uint32_t trial, const char *outcome, uint32_t steps,
                      const uint16_t final_cells[2]);
unsigned peer_outcomes(const PeerSummary *s);
void peer_set_layout(PeerSummary *s, const char *experiment, const char *const *rows, uint32_t n_rows, uint16_t red,
                     uint16_t blue);
/* Beliefs are well formed when each sums to 1 and there is one value per allowed policy. */
void peer_check_beliefs(PeerSummary *s, const double belief[4], uint32_t n_allowed, uint32_t n_values);
void peer_set_markers(PeerSummary *s, uint32_t n);
void peer_set_parameters(PeerSummary *s, const char *json);

/* {"counts", "outcomes" (with each seat's path: the cells of its states, then the final one),
 *  "layout", "beliefs_ok", "markers", "parameters"} */
void peer_print_observed(const PeerSummary *s, FILE *out);
/* {"outcomes": [...]} */
void peer_print_outcomes(const PeerSummary *s, FILE *out);

#ifdef __cplusplus
}
#endif

#endif
