#pragma once

// The replaying side: a Clock and a Transport that hand an Agent what a record's step frame
// says its step was handed, in the same order. Peers are matched by id, so a replay into a
// changed swarm file (a what-if, docs/record.md) may couple fewer peers (the others' samples
// are not handed) or name a peer the record never heard from (it never sends).

#include <string>
#include <vector>

#include "robosync/record/record_format.hpp"
#include "robosync/transport/transport.hpp"

namespace robosync::record {

class ReplayClock final : public transport::Clock {
 public:
  void set_frame(const StepFrame& f) noexcept {
    frame_ = &f;
    next_ = 0;
  }
  /// The frame's readings in turn; past them, the last one again (counted: the step read its
  /// clock more often than the recorded one did, so the replay is not the recorded run).
  [[nodiscard]] TimeNs now() const noexcept override;
  [[nodiscard]] std::uint64_t extra_readings() const noexcept { return extra_; }

 private:
  const StepFrame* frame_ = nullptr;
  mutable std::size_t next_ = 0;
  mutable std::uint64_t extra_ = 0;
};

class ReplayTransport final : public transport::Transport {
 public:
  /// `peer_ids`: the replayed agent's peers, in its slot order; `recorded_ids`: the record's
  /// slots (its header's peer_ids).
  ReplayTransport(std::string robot_id, std::vector<std::string> peer_ids, const std::vector<std::string>& recorded_ids);

  void set_frame(const StepFrame& f) noexcept {
    frame_ = &f;
    next_event_ = 0;
  }
  /// Peers of the replayed agent that the record has no slot for.
  [[nodiscard]] std::vector<std::string> unrecorded_peers() const;

  [[nodiscard]] const std::string& robot_id() const noexcept override { return robot_id_; }
  [[nodiscard]] std::span<const std::string> peer_ids() const noexcept override { return peer_ids_; }
  void publish_state(const transport::StateMessage& /*state*/) noexcept override { ++published_; }
  bool latest_peer_state(std::size_t slot, transport::StateMessage& out) noexcept override;
  bool poll_peer_event(transport::PeerEvent& out) noexcept override;
  bool latest_desired(transport::DesiredMessage& out) noexcept override;
  [[nodiscard]] std::uint64_t published() const noexcept { return published_; }

 private:
  std::string robot_id_;
  std::vector<std::string> peer_ids_;
  std::vector<int> recorded_slot_;  // per replayed slot: the record's, or -1
  std::vector<int> replayed_slot_;  // per recorded slot: the replay's, or -1
  const StepFrame* frame_ = nullptr;
  std::size_t next_event_ = 0;
  std::uint64_t published_ = 0;
};

}  // namespace robosync::record
