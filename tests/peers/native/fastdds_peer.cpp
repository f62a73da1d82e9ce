// A ROS 2 stand-in peer on Fast DDS 2.9 (the middleware family of rmw_fastrtps, ROS 2's
// default), with types from `fastddsgen` on the project's own IDL (`interactive_inference
// idl`). Same modes and JSON as the Cyclone C peer:
//
//   observe --trials N [--timeout S]     decode every topic until N outcomes, print a summary
//   seat --seat S --path UULLD --trials N [--timeout S]
//                                        answer each WorldState with the path's next move
//
// Environment: PEER_DOMAIN (DDS domain, default 0). QoS as rmw_fastrtps's defaults for
// rclcpp (reliable, keep-last 10; transient-local for latched topics); Fast DDS 2.9 writes XCDR1.
#include "interface.h"
#include "interfacePubSubTypes.h"
#include "peer_common.h"

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include <chrono>
#include <cstdlib>
#include <functional>
#include <memory>
#include <string>
#include <thread>
#include <vector>

using namespace eprosima::fastdds::dds;
namespace msgs = interactive_inference_msgs::msg::dds_;
using Clock = std::chrono::steady_clock;

namespace {

[[noreturn]] void fail(const std::string &what) {
  std::fprintf(stderr, "fastdds_peer: %s\n", what.c_str());
  std::exit(2);
}

// A reader of one topic with what to do with each sample of type T.
struct TopicReader {
  const char *name;
  DataReader *reader;
  std::function<unsigned(DataReader *)> take_all;
};

class Peer {
 public:
  explicit Peer(DomainId_t domain) {
    participant_ = DomainParticipantFactory::get_instance()->create_participant(domain, PARTICIPANT_QOS_DEFAULT);
    if (!participant_) fail("no participant");
    subscriber_ = participant_->create_subscriber(SUBSCRIBER_QOS_DEFAULT);
    publisher_ = participant_->create_publisher(PUBLISHER_QOS_DEFAULT);
    if (!subscriber_ || !publisher_) fail("no subscriber or publisher");
  }

  ~Peer() {
    participant_->delete_contained_entities();
    DomainParticipantFactory::get_instance()->delete_participant(participant_);
  }

  // A reader of `name` (ROS name, without `rt/`) whose valid samples go to `seen`.
  template <class PubSubType, class T>
  TopicReader reader(const char *name, bool latched, std::function<void(const T &)> seen) {
    DataReaderQos q = DATAREADER_QOS_DEFAULT;
    q.reliability().kind = RELIABLE_RELIABILITY_QOS;
    q.durability().kind = latched ? TRANSIENT_LOCAL_DURABILITY_QOS : VOLATILE_DURABILITY_QOS;
    q.history().kind = KEEP_LAST_HISTORY_QOS;
    q.history().depth = 1000;
    q.resource_limits().max_samples = 1000;
    q.resource_limits().max_samples_per_instance = 1000;
    DataReader *r = subscriber_->create_datareader(topic<PubSubType>(name), q);
    if (!r) fail(std::string("reader for ") + name);
    auto take_all = [seen](DataReader *from) {
      unsigned valid = 0;
      T sample;
      SampleInfo info;
      while (from->take_next_sample(&sample, &info) == ReturnCode_t::RETCODE_OK) {
        if (!info.valid_data) continue;
        valid++;
        if (seen) seen(sample);
      }
      return valid;
    };
    return TopicReader{name, r, take_all};
  }

  template <class PubSubType>
  DataWriter *writer(const char *name) {
    DataWriterQos q = DATAWRITER_QOS_DEFAULT;
    q.reliability().kind = RELIABLE_RELIABILITY_QOS;
    q.durability().kind = VOLATILE_DURABILITY_QOS;
    q.history().kind = KEEP_LAST_HISTORY_QOS;
    q.history().depth = 10;
    DataWriter *w = publisher_->create_datawriter(topic<PubSubType>(name), q);
    if (!w) fail(std::string("writer for ") + name);
    return w;
  }

 private:
  template <class PubSubType>
  Topic *topic(const char *name) {
    TypeSupport type(new PubSubType());
    type.register_type(participant_);  // registering a type twice is fine
    std::string dds_name = std::string("rt/") + name;
    TopicDescription *existing = participant_->lookup_topicdescription(dds_name);
    if (existing) return static_cast<Topic *>(existing);
    Topic *t = participant_->create_topic(dds_name, type.get_type_name(), TOPIC_QOS_DEFAULT);
    if (!t) fail("topic " + dds_name);
    return t;
  }

  DomainParticipant *participant_ = nullptr;
  Subscriber *subscriber_ = nullptr;
  Publisher *publisher_ = nullptr;
};

void on_outcome(PeerSummary *summary, const msgs::TrialOutcome_ &m) {
  uint16_t final_cells[2] = {0, 0};
  for (size_t i = 0; i < m.final_cells().size() && i < 2; i++) final_cells[i] = m.final_cells()[i];
  peer_add_outcome(summary, m.run(), m.trial(), m.outcome().c_str(), m.steps(), final_cells);
}

int observe(Peer &peer, const PeerArgs &args) {
  PeerSummary *summary = peer_summary_new();
  auto diagnostics = [summary](const msgs::AgentDiagnostics_ &m) {
    peer_check_beliefs(summary, m.context_belief().data(), m.allowed_policies().size(), m.policy_values().size());
  };
  std::vector<TopicReader> readers;
  readers.push_back(peer.reader<msgs::MazeLayout_PubSubType, msgs::MazeLayout_>(
      "maze/layout", true, [summary](const msgs::MazeLayout_ &m) {
        std::vector<const char *> rows;
        for (const auto &r : m.rows()) rows.push_back(r.c_str());
        peer_set_layout(summary, m.experiment().c_str(), rows.data(), rows.size(), m.red_goal(), m.blue_goal());
      }));
  readers.push_back(peer.reader<visualization_msgs::msg::dds_::MarkerArray_PubSubType, visualization_msgs::msg::dds_::MarkerArray_>(
      "maze/markers", true,
      [summary](const visualization_msgs::msg::dds_::MarkerArray_ &m) { peer_set_markers(summary, m.markers().size()); }));
  readers.push_back(peer.reader<std_msgs::msg::dds_::String_PubSubType, std_msgs::msg::dds_::String_>(
      "world/parameters", true,
      [summary](const std_msgs::msg::dds_::String_ &m) { peer_set_parameters(summary, m.data().c_str()); }));
  readers.push_back(peer.reader<msgs::WorldState_PubSubType, msgs::WorldState_>(
      "world/state", false, [summary](const msgs::WorldState_ &m) {
        uint16_t white = m.cells().size() > 0 ? m.cells()[0] : 0, grey = m.cells().size() > 1 ? m.cells()[1] : 0;
        peer_add_state(summary, m.run(), m.trial(), m.step(), white, grey);
      }));
  readers.push_back(peer.reader<msgs::AgentAction_PubSubType, msgs::AgentAction_>("agents/action", false, nullptr));
  readers.push_back(peer.reader<msgs::AgentDiagnostics_PubSubType, msgs::AgentDiagnostics_>(
      "agents/white/diagnostics", false, diagnostics));
  readers.push_back(peer.reader<msgs::AgentDiagnostics_PubSubType, msgs::AgentDiagnostics_>(
      "agents/grey/diagnostics", false, diagnostics));
  using Pose = geometry_msgs::msg::dds_::PoseStamped_;
  using PosePubSub = geometry_msgs::msg::dds_::PoseStamped_PubSubType;
  readers.push_back(peer.reader<PosePubSub, Pose>("agents/white/pose", false, nullptr));
  readers.push_back(peer.reader<PosePubSub, Pose>("agents/grey/pose", false, nullptr));
  readers.push_back(peer.reader<msgs::TrialOutcome_PubSubType, msgs::TrialOutcome_>(
      "world/outcome", false, [summary](const msgs::TrialOutcome_ &m) { on_outcome(summary, m); }));
  for (const auto &r : readers) peer_count_topic(summary, r.name, 0);
  auto deadline = Clock::now() + std::chrono::duration<double>(args.timeout_s);
  auto drain_until = Clock::time_point::max();
  while (Clock::now() < deadline && Clock::now() < drain_until) {
    if (drain_until == Clock::time_point::max() && peer_outcomes(summary) >= args.trials)
      drain_until = Clock::now() + std::chrono::milliseconds(500);
    for (auto &r : readers) peer_count_topic(summary, r.name, r.take_all(r.reader));
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  peer_print_observed(summary, stdout);
  peer_summary_free(summary);
  return 0;
}

int seat(Peer &peer, const PeerArgs &args) {
  PeerSummary *summary = peer_summary_new();
  DataWriter *actions = peer.writer<msgs::AgentAction_PubSubType>("agents/action");
  TopicReader states = peer.reader<msgs::WorldState_PubSubType, msgs::WorldState_>(
      "world/state", false, [&](const msgs::WorldState_ &s) {
        msgs::AgentAction_ a;
        a.agent(args.seat);
        a.run(s.run());
        a.trial(s.trial());
        a.step(s.step());
        a.move(peer_move_at(args.path, s.step()));
        a.predicted_other_move(0);
        if (!actions->write(&a)) std::fprintf(stderr, "fastdds_peer: write failed\n");
      });
  TopicReader outcomes = peer.reader<msgs::TrialOutcome_PubSubType, msgs::TrialOutcome_>(
      "world/outcome", false, [summary](const msgs::TrialOutcome_ &m) { on_outcome(summary, m); });
  auto deadline = Clock::now() + std::chrono::duration<double>(args.timeout_s);
  while (peer_outcomes(summary) < args.trials && Clock::now() < deadline) {
    states.take_all(states.reader);
    outcomes.take_all(outcomes.reader);
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  peer_print_outcomes(summary, stdout);
  peer_summary_free(summary);
  return 0;
}

}  // namespace

int main(int argc, char **argv) {
  PeerArgs args;
  if (!peer_parse_args(argc, argv, &args)) return 2;
  const char *domain = std::getenv("PEER_DOMAIN");
  int rc;
  {
    Peer peer(domain ? std::atoi(domain) : 0);
    rc = args.observe ? observe(peer, args) : seat(peer, args);
    std::fflush(stdout);
  }
  return rc;
}
