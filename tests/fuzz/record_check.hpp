#pragma once

// The property the agent record fuzzer checks, shared with its regression test
// (tests/unit/record/fuzz_regression_test.cpp), which replays tests/fuzz/regressions/record/ and
// the seeds.
//
// `robosync replay` reads records from wherever the user copied them: cut short by a killed
// agent, damaged on a disk, of another version or not records at all. Whatever the bytes, the
// reader refuses them (RecordError) or reads steps until it ends, saying why; nothing else
// escapes, no read goes past the input, and no count in the bytes makes it allocate more than
// the input could describe. Every frame it hands out fits its header (the measurement has the
// header's joint count, one hand-over per peer slot, events for existing slots), and the
// replaying transport and clock hand it on without fault.

#include <cstdint>
#include <sstream>
#include <string>

#include "robosync/record/record_reader.hpp"
#include "robosync/record/replay_transport.hpp"

namespace robosync::fuzz {

inline void check_record(const std::uint8_t* data, std::size_t size) {
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  try {
    record::RecordReader reader(in, "fuzz.rec");
    const auto& h = reader.header();
    record::ReplayClock clock;
    record::ReplayTransport net(h.robot_id, h.peer_ids, h.peer_ids);
    record::StepFrame f;
    transport::StateMessage m;
    transport::DesiredMessage d;
    transport::PeerEvent e;
    while (reader.next(f)) {
      if (f.q.size() != h.dof || f.qd.size() != h.dof || (f.qdd.size() != 0 && f.qdd.size() != h.dof) ||
          f.peer_handed.size() != h.peer_ids.size()) {
        __builtin_trap();  // a frame the reader should have refused
      }
      clock.set_frame(f);
      net.set_frame(f);
      (void)clock.now();
      (void)net.latest_desired(d);
      for (std::size_t s = 0; s < h.peer_ids.size(); ++s) (void)net.latest_peer_state(s, m);
      while (net.poll_peer_event(e)) {
        if (e.slot >= h.peer_ids.size()) __builtin_trap();
      }
    }
    if (reader.ending() == record::RecordReader::Ending::None && reader.started()) __builtin_trap();
    if (reader.ending_text().empty() && reader.started()) __builtin_trap();
  } catch (const record::RecordError&) {
    // Refused, with what is wrong: the expected outcome for most inputs.
  }
}

}  // namespace robosync::fuzz
