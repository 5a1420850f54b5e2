#pragma once

// The recording side (docs/record.md): a Clock and a Transport that stand between an Agent and
// the real ones, pass every call through and keep what the step was handed; after the step,
// end_step() encodes it as one frame. Where the frame goes (a file, from a writer thread) is the
// caller's business. Nothing here allocates once constructed: the control step stays
// real-time safe with recording on.

#include <array>
#include <cstdint>
#include <string_view>
#include <vector>

#include "robosync/agent/agent.hpp"
#include "robosync/record/record_format.hpp"
#include "robosync/transport/transport.hpp"

namespace robosync::record {

class Recorder {
 public:
  /// `net` must be the transport the Agent would otherwise get, `header` the record's (its
  /// peer_ids and dof size what is kept). Both must outlive the Recorder.
  Recorder(const transport::Clock& clock, transport::Transport& net, RecordHeader header);
  Recorder(const Recorder&) = delete;
  Recorder& operator=(const Recorder&) = delete;

  /// Give these to the Agent instead of the real ones.
  [[nodiscard]] const transport::Clock& clock() const noexcept { return clock_; }
  [[nodiscard]] transport::Transport& transport() noexcept { return net_; }

  /// The frames that are not steps (they allocate: before and after the run).
  [[nodiscard]] std::vector<char> header_frame() const;
  [[nodiscard]] static std::vector<char> start_frame(const RecordStart& start);
  [[nodiscard]] static std::vector<char> end_frame(const RecordEnd& end);

  /// Before Agent::step: the step's index, its time since the start on the loop's clock and the
  /// measurement the step is given.
  void begin_step(std::int64_t step, TimeNs run_time, const agent::Measurement& m) noexcept;
  /// After Agent::step: the step as one frame, valid until the next begin_step. Empty when it
  /// could not be kept whole (more clock readings or events than its room, or peer messages
  /// larger than any the swarm sends): counted in unencodable(). Its checksum is left for
  /// seal_frames(), which whoever writes it calls (off the control thread: a CRC of a few
  /// hundred bytes costs about what encoding them does).
  [[nodiscard]] std::string_view end_step() noexcept;
  /// Fills in the checksum of every frame in [data, data + size), whole frames that start at
  /// byte `file_offset` of a record (the magic, at 0, is skipped). Frames already sealed stay as
  /// they are.
  static void seal_frames(char* data, std::size_t size, std::uint64_t file_offset) noexcept;
  [[nodiscard]] std::uint64_t unencodable() const noexcept { return unencodable_; }

 private:
  class RecordingClock final : public transport::Clock {
   public:
    RecordingClock(const transport::Clock& inner, Recorder& owner) : inner_(inner), owner_(owner) {}
    [[nodiscard]] TimeNs now() const noexcept override;

   private:
    const transport::Clock& inner_;
    Recorder& owner_;
  };
  class RecordingTransport final : public transport::Transport {
   public:
    RecordingTransport(transport::Transport& inner, Recorder& owner) : inner_(inner), owner_(owner) {}
    [[nodiscard]] const std::string& robot_id() const noexcept override { return inner_.robot_id(); }
    [[nodiscard]] std::span<const std::string> peer_ids() const noexcept override { return inner_.peer_ids(); }
    void publish_state(const transport::StateMessage& state) noexcept override { inner_.publish_state(state); }
    bool latest_peer_state(std::size_t slot, transport::StateMessage& out) noexcept override;
    bool poll_peer_event(transport::PeerEvent& out) noexcept override;
    bool latest_desired(transport::DesiredMessage& out) noexcept override;
    [[nodiscard]] transport::PeerLinkStats peer_stats(std::size_t slot) const noexcept override {
      return inner_.peer_stats(slot);
    }

   private:
    transport::Transport& inner_;
    Recorder& owner_;
  };

  static constexpr std::size_t kMaxClockReadings = 8;
  static constexpr std::size_t kMaxEvents = 256;

  RecordHeader header_;
  RecordingClock clock_;
  RecordingTransport net_;
  // The step being recorded. `desired` and `peers[s]` hold the message last handed (compared
  // with the next one to tell New from Same).
  StepFrame cur_;
  std::array<TimeNs, kMaxClockReadings> clock_readings_{};
  std::size_t clock_count_ = 0;
  std::size_t event_count_ = 0;
  bool overflow_ = false;
  bool qdd_present_ = false;
  bool desired_seen_ = false;
  std::vector<char> peer_seen_;  // per slot: a message was handed before
  std::vector<char> buffer_;     // the encoded frame
  std::uint64_t unencodable_ = 0;
};

}  // namespace robosync::record
