#pragma once

// The property the peer-sample fuzzer checks, shared with its regression test
// (tests/unit/agent/fuzz_regression_test.cpp), which replays tests/fuzz/regressions/peer_samples/.
//
// The bytes are read as a stream of peer state samples (ids, writers, incarnations, sequence
// numbers, stamps, vector sizes and values: NaN, ±Inf, 1e300, denormals, raw bit patterns)
// arriving at an agent over the sim transport and at the DDS backends' receive bookkeeping
// (PeerSlots), one control step per sample. Whatever arrives: the validator's "ok" means a
// well-formed, finite, bounded sample; the agent's command and coupled reference stay finite
// and bounded; its counters account for no more samples than were offered.

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <memory>
#include <string>

#include "fuzz_bytes.hpp"
#include "robosync/agent/agent.hpp"
#include "robosync/agent/sample_check.hpp"
#include "robosync/control/pd_plus.hpp"
#include "robosync/plants/planar_arm.hpp"
#include "robosync/transport/peer_slots.hpp"
#include "robosync/transport/sim_transport.hpp"

namespace robosync::fuzz {

inline void check_peer_samples(const std::uint8_t* data, std::size_t size) {
  using agent::Vector;
  constexpr transport::TimeNs kMs = 1'000'000;
  Bytes in(data, size);

  transport::ManualClock clock;
  transport::SimNetwork net(1, 0.5);
  auto a = net.connect("a", {"b"});
  auto b = net.connect("b", {"a"});
  plants::PlanarArm arm({plants::PlanarLink::uniform_rod(0.5, 2.0), plants::PlanarLink::uniform_rod(0.4, 1.5)},
                        plants::Plane::Vertical);
  agent::AgentOptions options;
  options.rejoin_blend_s = 0.0;
  const Vector gain = Vector::Constant(2, 1.0);
  agent::Agent sut(clock, *a,
                   std::make_unique<control::PdPlusController>(std::make_unique<plants::PlanarArm>(arm), Vector::Constant(2, 100.0),
                                                               Vector::Constant(2, 20.0)),
                   {gain}, options);
  const std::vector<std::string> peers{"b"};
  transport::PeerSlots<int> slots("a", peers, 0.0);  // no lease: a silent writer may be replaced at once
  const agent::SampleRules rules{"b", control::CouplingSpace::Joint, 2, 2, options.sample_bounds, 5 * kMs, 50 * kMs};

  const Vector q_a = Vector::Constant(2, 0.2), zero = Vector::Zero(2);
  Vector u = Vector::Zero(2);
  transport::DesiredMessage d;
  d.q = Vector::Constant(2, 0.1);
  d.qd = zero;
  d.qdd = zero;
  std::uint64_t offered = 0;
  for (int k = 1; k <= 64 && !in.empty(); ++k) {
    const transport::TimeNs now = k * kMs;
    transport::StateMessage m;
    const std::uint8_t id = in.u8();
    m.robot_id = id % 4 == 0 ? "b" : id % 4 == 1 ? "a" : id % 4 == 2 ? "c" : std::string(id % 7, 'b');
    const int writer = in.u8() % 3;
    m.incarnation = in.u8() % 3;
    const std::uint8_t seq_kind = in.u8();
    m.sequence = seq_kind < 128 ? static_cast<std::uint64_t>(k) + seq_kind % 5 - 2 : in.raw<std::uint64_t>();
    const std::uint8_t time_kind = in.u8();
    m.source_time = time_kind < 128 ? now - (time_kind % 100) * kMs / 10 : in.raw<transport::TimeNs>();
    const std::uint8_t shape = in.u8();
    auto fill = [&](Vector& v, int n) {
      v.resize(n);
      for (int j = 0; j < n; ++j) v[j] = in.value();
    };
    const int n = shape < 192 ? 2 : shape % 5;
    fill(m.q, n);
    fill(m.qd, shape < 224 ? n : (shape >> 3) % 4);
    fill(m.qdd, n);

    const auto verdict = agent::check_sample(m, rules, now);
    if (verdict == agent::SampleVerdict::Ok) {
      if (m.robot_id != "b" || m.q.size() != 2 || m.qd.size() != 2 || m.qdd.size() != 2) sample_property_broken("ok: malformed");
      for (const Vector* v : {&m.q, &m.qd, &m.qdd}) {
        if (!v->allFinite()) sample_property_broken("ok: not finite");
      }
      if (m.q.cwiseAbs().maxCoeff() > rules.bounds.position || m.qd.cwiseAbs().maxCoeff() > rules.bounds.velocity ||
          m.qdd.cwiseAbs().maxCoeff() > rules.bounds.acceleration) {
        sample_property_broken("ok: out of bounds");
      }
    }
    slots.file(m.robot_id, m.incarnation, m.sequence, m.source_time, 1, writer, [&](transport::StateMessage& s) {
      s.q = m.q;
      s.qd = m.qd;
      s.qdd = m.qdd;
    });
    transport::StateMessage latest;
    if (slots.latest(0, latest) && latest.robot_id != "b") sample_property_broken("a slot holds another robot's sample");

    b->publish_state(m);
    ++offered;
    d.sequence = static_cast<std::uint64_t>(k);
    d.source_time = now;
    net.coordinator().publish_desired(d);
    clock.set(now);
    net.deliver_until(now);
    const agent::Measurement meas{&q_a, &zero, &zero};
    (void)sut.step(meas, u);
    if (!u.allFinite()) sample_property_broken("a non-finite command");
    const Vector& r = sut.last_step().reference_q;
    if (!r.allFinite()) sample_property_broken("a non-finite coupled reference");
    // q_r = q_d − K (q_a − q̂_b): bounded by the sample bound (plus q_d's own change since the
    // sample, under the reference prediction, which is zero here: q_d is constant).
    if ((r - d.q).cwiseAbs().maxCoeff() > gain.maxCoeff() * (q_a.cwiseAbs().maxCoeff() + rules.bounds.position) + 1e-9) {
      sample_property_broken("a peer beyond the sample bounds reached the reference");
    }
  }
  const auto& c = sut.counters();
  const std::uint64_t counted = c.samples_accepted + c.dropped_nonfinite + c.dropped_dimension + c.dropped_wrong_id +
                                c.dropped_future + c.dropped_backwards + c.dropped_out_of_range + c.dropped_stale;
  if (counted > offered) sample_property_broken("more samples counted than offered");
  if (sut.safe_stop().tripped()) sample_property_broken("a peer's sample stopped the agent");
}

}  // namespace robosync::fuzz
