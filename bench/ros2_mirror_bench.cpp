// What the ROS 2 mirror costs the control loop (docs/ros2.md, "Cost"): one JointState publish
// on Fast DDS (reliable, keep last 10: ROS 2's default QoS) next to the baseline every control
// step already pays, the robosync state publish (best effort, keyed), in the same run. Both
// writers have a real subscriber on loopback UDP: Cyclone DDS readers in this process (another
// vendor, so no intra-process shortcut), a robosync agent endpoint for the state and a plain
// reader of the ROS 2 type with ROS 2's default QoS for the mirror. The `allocs` counter is heap
// allocations per publish (operator new and malloc, Fast DDS's own included).
//
//   robosync_bench_ros2_mirror --benchmark_min_time=2 --benchmark_repetitions=3
//
// DDS domain 110, a partition of this process's own.

#include <benchmark/benchmark.h>
#include <dds/dds.h>
#include <unistd.h>

#include <chrono>
#include <thread>

#include "robosync/transport/cyclonedds.hpp"
#include "robosync/transport/dds.hpp"
#include "robosync/transport/ros2.hpp"
#include "robosync/transport/dds_factory.hpp"
#include "sensor_msgs/msg/JointState.h"
#include "support/allocation_counter.hpp"

namespace {

namespace rt = robosync::transport;
constexpr int kDomain = 110;
constexpr int kJoints = 2;

rt::DdsConfig config() {
  rt::DdsConfig c;
  c.domain_id = kDomain;
  c.partition = "ros2-mirror-bench-" + std::to_string(::getpid());
  c.lease_s = 1.0;
  return c;
}

template <class F>
void wait_for(F&& matched) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(15);
  while (!matched() && std::chrono::steady_clock::now() < end) std::this_thread::sleep_for(std::chrono::milliseconds(10));
}

/// Cyclone readers that take what arrives (a listener, so their history never fills).
struct CycloneJointStateReader {
  explicit CycloneJointStateReader(const std::string& topic) {
    participant = dds_create_participant(kDomain, nullptr, nullptr);
    const dds_entity_t t = dds_create_topic(participant, &sensor_msgs_msg_dds__JointState__desc, topic.c_str(), nullptr, nullptr);
    dds_qos_t* q = dds_create_qos();
    dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
    dds_qset_durability(q, DDS_DURABILITY_VOLATILE);
    dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 10);
    dds_listener_t* l = dds_create_listener(nullptr);
    dds_lset_data_available(l, [](dds_entity_t rd, void*) {
      void* buf[16] = {};
      dds_sample_info_t info[16];
      dds_return_t n = 0;
      while ((n = dds_take(rd, buf, info, 16, 16)) > 0) dds_return_loan(rd, buf, n);
    });
    reader = dds_create_reader(participant, t, q, l);
    dds_delete_listener(l);
    dds_delete_qos(q);
  }
  ~CycloneJointStateReader() { dds_delete(participant); }
  [[nodiscard]] bool matched() const {
    dds_subscription_matched_status_t st{};
    dds_get_subscription_matched_status(reader, &st);
    return st.current_count > 0;
  }
  dds_entity_t participant = 0;
  dds_entity_t reader = 0;
};

rt::Vector joints(double x) { return rt::Vector::Constant(kJoints, x); }

void report_allocs(benchmark::State& state, long before) {
  state.counters["allocs"] =
      benchmark::Counter(static_cast<double>(robosync::testing::allocation_count() - before), benchmark::Counter::kAvgIterations);
}

/// Baseline: the state sample every control step publishes anyway.
void BM_StatePublish(benchmark::State& state) {
  const auto c = config();
  auto writer = rt::make_dds_agent(rt::Middleware::FastDds, c, "a", {"b"});
  auto peer = rt::make_dds_agent(rt::Middleware::CycloneDds, c, "b", {"a"});
  rt::StateMessage m;
  m.robot_id = "a";
  m.incarnation = 1;
  m.q = joints(0.1), m.qd = joints(0.2), m.qdd = joints(0.3);
  wait_for([&] {
    m.sequence += 1;
    writer->publish_state(m);
    return peer->peer_stats(0).received > 0;
  });
  const long before = robosync::testing::allocation_count();
  for (auto _ : state) {
    m.sequence += 1;
    m.q[0] += 1e-6;
    writer->publish_state(m);
  }
  report_allocs(state, before);
}

/// The mirror: one sensor_msgs/JointState, with a ROS 2-default reader matched or none at all.
void BM_Ros2MirrorPublish(benchmark::State& state) {
  const bool with_reader = state.range(0) != 0;
  const auto c = config();
  const std::string topic = rt::ros2::dds_topic(rt::ros2::joint_states_topic("bench_" + std::to_string(::getpid()), "a"));
  auto writer = rt::ros2::make_joint_state_writer(rt::Middleware::FastDds, c, "bench", {"/", "bench"}, topic, {"joint1", "joint2"});
  std::unique_ptr<CycloneJointStateReader> reader;
  if (with_reader) {
    reader = std::make_unique<CycloneJointStateReader>(topic);
    wait_for([&] { return reader->matched() && writer->matched() > 0; });
  }
  rt::Vector q = joints(0.1);
  const rt::Vector qd = joints(0.2), tau = joints(0.3);
  rt::TimeNs stamp = 1'000'000'000;
  writer->publish(stamp, q, qd, tau);  // sizes the sample once
  const long before = robosync::testing::allocation_count();
  for (auto _ : state) {
    stamp += 1'000'000;
    q[0] += 1e-6;
    writer->publish(stamp, q, qd, tau);
  }
  report_allocs(state, before);
  state.counters["matched"] = writer->matched();
}

}  // namespace

BENCHMARK(BM_StatePublish)->UseRealTime();
BENCHMARK(BM_Ros2MirrorPublish)->Arg(1)->ArgName("with_reader")->UseRealTime();
BENCHMARK(BM_Ros2MirrorPublish)->Arg(0)->ArgName("with_reader")->UseRealTime();

int main(int argc, char** argv) {
  // Cyclone on loopback, as the project's tests run it (unless CYCLONEDDS_URI says otherwise).
  const char* uri = std::getenv("CYCLONEDDS_URI");
  if (uri == nullptr || *uri == '\0') dds_create_domain(kDomain, rt::cyclonedds_domain_config(config()).c_str());
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
