#include "robosync/record/replay_transport.hpp"

#include <algorithm>

namespace robosync::record {

TimeNs ReplayClock::now() const noexcept {
  if (frame_ == nullptr || frame_->clock.empty()) {
    ++extra_;
    return 0;
  }
  if (next_ < frame_->clock.size()) return frame_->clock[next_++];
  ++extra_;
  return frame_->clock.back();
}

ReplayTransport::ReplayTransport(std::string robot_id, std::vector<std::string> peer_ids,
                                 const std::vector<std::string>& recorded_ids)
    : robot_id_(std::move(robot_id)), peer_ids_(std::move(peer_ids)), replayed_slot_(recorded_ids.size(), -1) {
  for (std::size_t s = 0; s < peer_ids_.size(); ++s) {
    const auto it = std::find(recorded_ids.begin(), recorded_ids.end(), peer_ids_[s]);
    const int r = it == recorded_ids.end() ? -1 : static_cast<int>(it - recorded_ids.begin());
    recorded_slot_.push_back(r);
    if (r >= 0) replayed_slot_[static_cast<std::size_t>(r)] = static_cast<int>(s);
  }
}

std::vector<std::string> ReplayTransport::unrecorded_peers() const {
  std::vector<std::string> out;
  for (std::size_t s = 0; s < peer_ids_.size(); ++s) {
    if (recorded_slot_[s] < 0) out.push_back(peer_ids_[s]);
  }
  return out;
}

bool ReplayTransport::latest_peer_state(std::size_t slot, transport::StateMessage& out) noexcept {
  if (frame_ == nullptr || slot >= recorded_slot_.size() || recorded_slot_[slot] < 0) return false;
  const auto r = static_cast<std::size_t>(recorded_slot_[slot]);
  if (frame_->peer_handed[r] == Handed::Nothing) return false;
  out = frame_->peers[r];  // New or Same: the frame holds the message last handed
  return true;
}

bool ReplayTransport::poll_peer_event(transport::PeerEvent& out) noexcept {
  if (frame_ == nullptr) return false;
  while (next_event_ < frame_->events.size()) {
    const auto& e = frame_->events[next_event_++];
    if (e.slot >= replayed_slot_.size() || replayed_slot_[e.slot] < 0) continue;  // a peer this agent does not couple
    out = e;
    out.slot = static_cast<std::size_t>(replayed_slot_[e.slot]);
    return true;
  }
  return false;
}

bool ReplayTransport::latest_desired(transport::DesiredMessage& out) noexcept {
  if (frame_ == nullptr || frame_->desired_handed == Handed::Nothing) return false;
  out = frame_->desired;
  return true;
}

}  // namespace robosync::record
