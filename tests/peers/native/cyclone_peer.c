/* A ROS 2 stand-in peer on Cyclone DDS's C API (the 0.10 series that rmw_cyclonedds uses in
 * Humble and Jazzy), with types from `idlc` on the project's own IDL (`interactive_inference
 * idl`). Same modes and JSON as the Fast DDS peer:
 *
 *   observe --trials N [--timeout S]     decode every topic until N outcomes, print a summary
 *   seat --seat S --path UULLD --trials N [--timeout S]
 *                                        answer each WorldState with the path's next move
 *
 * Environment: PEER_DOMAIN (DDS domain, default 0). QoS as rclpy's defaults (reliable,
 * keep-last 10; transient-local for latched topics), XCDR1 as rmw_cyclonedds writes. */
#include "dds/dds.h"
#include "interface.h"
#include "peer_common.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define MSG(name) interactive_inference_msgs_msg_dds__##name##_
#define DESC(name) &interactive_inference_msgs_msg_dds__##name##__desc

static dds_qos_t *topic_qos(bool latched, int32_t depth) {
  dds_qos_t *q = dds_create_qos();
  dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
  dds_qset_history(q, DDS_HISTORY_KEEP_LAST, depth);
  dds_data_representation_id_t xcdr1 = DDS_DATA_REPRESENTATION_XCDR1;
  dds_qset_data_representation(q, 1, &xcdr1);
  if (latched) {
    dds_qset_durability(q, DDS_DURABILITY_TRANSIENT_LOCAL);
    dds_qset_durability_service(q, 0, DDS_HISTORY_KEEP_LAST, 10, DDS_LENGTH_UNLIMITED, DDS_LENGTH_UNLIMITED,
                                DDS_LENGTH_UNLIMITED);
  } else {
    dds_qset_durability(q, DDS_DURABILITY_VOLATILE);
  }
  return q;
}

static dds_entity_t reader(dds_entity_t dp, const char *name, const dds_topic_descriptor_t *desc, bool latched) {
  char dds_name[128];
  snprintf(dds_name, sizeof dds_name, "rt/%s", name);
  dds_qos_t *tq = topic_qos(latched, 10), *rq = topic_qos(latched, 10000);
  dds_entity_t topic = dds_create_topic(dp, desc, dds_name, tq, NULL);
  dds_entity_t r = topic < 0 ? topic : dds_create_reader(dp, topic, rq, NULL);
  dds_delete_qos(tq);
  dds_delete_qos(rq);
  if (r < 0) {
    fprintf(stderr, "cyclone_peer: reader for %s: %s\n", dds_name, dds_strretcode(r));
    exit(2);
  }
  return r;
}

static dds_entity_t writer(dds_entity_t dp, const char *name, const dds_topic_descriptor_t *desc) {
  char dds_name[128];
  snprintf(dds_name, sizeof dds_name, "rt/%s", name);
  dds_qos_t *q = topic_qos(false, 10);
  dds_entity_t topic = dds_create_topic(dp, desc, dds_name, q, NULL);
  dds_entity_t w = topic < 0 ? topic : dds_create_writer(dp, topic, q, NULL);
  dds_delete_qos(q);
  if (w < 0) {
    fprintf(stderr, "cyclone_peer: writer for %s: %s\n", dds_name, dds_strretcode(w));
    exit(2);
  }
  return w;
}

enum { MAX_TAKE = 64 };

/* Takes what `r` holds: calls `seen(sample, ctx)` for each valid one; returns how many. */
static unsigned take_all(dds_entity_t r, void (*seen)(const void *, void *), void *ctx) {
  void *samples[MAX_TAKE] = {NULL};
  dds_sample_info_t infos[MAX_TAKE];
  unsigned valid = 0;
  dds_return_t n;
  while ((n = dds_take(r, samples, infos, MAX_TAKE, MAX_TAKE)) > 0) {
    for (dds_return_t i = 0; i < n; i++) {
      if (infos[i].valid_data) {
        valid++;
        if (seen) seen(samples[i], ctx);
      }
    }
    dds_return_loan(r, samples, n);
  }
  return valid;
}

static void on_state(const void *s, void *ctx) {
  const MSG(WorldState) *m = s;
  uint16_t white = m->cells._length > 0 ? m->cells._buffer[0] : 0;
  uint16_t grey = m->cells._length > 1 ? m->cells._buffer[1] : 0;
  peer_add_state(ctx, m->run, m->trial, m->step, white, grey);
}

static void on_outcome(const void *s, void *ctx) {
  const MSG(TrialOutcome) *m = s;
  uint16_t final[2] = {0, 0};
  for (uint32_t i = 0; i < m->final_cells._length && i < 2; i++) final[i] = m->final_cells._buffer[i];
  peer_add_outcome(ctx, m->run, m->trial, m->outcome, m->steps, final);
}

static void on_layout(const void *s, void *ctx) {
  const MSG(MazeLayout) *m = s;
  peer_set_layout(ctx, m->experiment, (const char *const *)m->rows._buffer, m->rows._length, m->red_goal, m->blue_goal);
}

static void on_diagnostics(const void *s, void *ctx) {
  const MSG(AgentDiagnostics) *m = s;
  peer_check_beliefs(ctx, m->context_belief, m->allowed_policies._length, m->policy_values._length);
}

static void on_markers(const void *s, void *ctx) {
  peer_set_markers(ctx, ((const visualization_msgs_msg_dds__MarkerArray_ *)s)->markers._length);
}

static void on_parameters(const void *s, void *ctx) {
  peer_set_parameters(ctx, ((const std_msgs_msg_dds__String_ *)s)->data);
}

static int observe(dds_entity_t dp, const PeerArgs *args) {
  struct {
    const char *name;
    const dds_topic_descriptor_t *desc;
    bool latched;
    void (*seen)(const void *, void *);
    dds_entity_t reader;
  } specs[] = {
      {"maze/layout", DESC(MazeLayout), true, on_layout, 0},
      {"maze/markers", &visualization_msgs_msg_dds__MarkerArray__desc, true, on_markers, 0},
      {"world/parameters", &std_msgs_msg_dds__String__desc, true, on_parameters, 0},
      {"world/state", DESC(WorldState), false, on_state, 0},
      {"agents/action", DESC(AgentAction), false, NULL, 0},
      {"agents/white/diagnostics", DESC(AgentDiagnostics), false, on_diagnostics, 0},
      {"agents/grey/diagnostics", DESC(AgentDiagnostics), false, on_diagnostics, 0},
      {"agents/white/pose", &geometry_msgs_msg_dds__PoseStamped__desc, false, NULL, 0},
      {"agents/grey/pose", &geometry_msgs_msg_dds__PoseStamped__desc, false, NULL, 0},
      {"world/outcome", DESC(TrialOutcome), false, on_outcome, 0},
  };
  enum { N_SPECS = sizeof specs / sizeof specs[0] };
  PeerSummary *summary = peer_summary_new();
  for (size_t i = 0; i < N_SPECS; i++) {
    specs[i].reader = reader(dp, specs[i].name, specs[i].desc, specs[i].latched);
    peer_count_topic(summary, specs[i].name, 0);
  }
  dds_time_t deadline = dds_time() + DDS_SECS(args->timeout_s), drain_until = 0;
  while (dds_time() < deadline && (drain_until == 0 || dds_time() < drain_until)) {
    if (drain_until == 0 && peer_outcomes(summary) >= args->trials) drain_until = dds_time() + DDS_MSECS(500);
    for (size_t i = 0; i < N_SPECS; i++)
      peer_count_topic(summary, specs[i].name, take_all(specs[i].reader, specs[i].seen, summary));
    dds_sleepfor(DDS_MSECS(2));
  }
  peer_print_observed(summary, stdout);
  peer_summary_free(summary);
  return 0;
}

static int seat(dds_entity_t dp, const PeerArgs *args) {
  dds_entity_t states = reader(dp, "world/state", DESC(WorldState), false);
  dds_entity_t outcomes = reader(dp, "world/outcome", DESC(TrialOutcome), false);
  dds_entity_t actions = writer(dp, "agents/action", DESC(AgentAction));
  PeerSummary *summary = peer_summary_new();
  dds_time_t deadline = dds_time() + DDS_SECS(args->timeout_s);
  while (peer_outcomes(summary) < args->trials && dds_time() < deadline) {
    void *samples[MAX_TAKE] = {NULL};
    dds_sample_info_t infos[MAX_TAKE];
    dds_return_t n = dds_take(states, samples, infos, MAX_TAKE, MAX_TAKE);
    for (dds_return_t i = 0; i < n; i++) {
      if (!infos[i].valid_data) continue;
      const MSG(WorldState) *s = samples[i];
      MSG(AgentAction) a = {.agent = (char *)args->seat, .run = s->run, .trial = s->trial, .step = s->step,
                            .move = peer_move_at(args->path, s->step), .predicted_other_move = 0};
      dds_return_t rc = dds_write(actions, &a);
      if (rc < 0) fprintf(stderr, "cyclone_peer: write: %s\n", dds_strretcode(rc));
    }
    if (n > 0) dds_return_loan(states, samples, n);
    take_all(outcomes, on_outcome, summary);
    dds_sleepfor(DDS_MSECS(1));
  }
  dds_sleepfor(DDS_MSECS(200));
  peer_print_outcomes(summary, stdout);
  peer_summary_free(summary);
  return 0;
}

int main(int argc, char **argv) {
  PeerArgs args;
  if (!peer_parse_args(argc, argv, &args)) return 2;
  const char *domain = getenv("PEER_DOMAIN");
  dds_entity_t dp = dds_create_participant(domain ? (dds_domainid_t)atoi(domain) : 0, NULL, NULL);
  if (dp < 0) {
    fprintf(stderr, "cyclone_peer: participant: %s\n", dds_strretcode(dp));
    return 2;
  }
  int rc = args.observe ? observe(dp, &args) : seat(dp, &args);
  fflush(stdout);
  dds_delete(dp);
  return rc;
}
