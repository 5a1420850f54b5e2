#pragma once

// Reads an agent record frame by frame (a record of hours need not fit in memory). A record
// that is not one, has another format version or a damaged header is refused (RecordError,
// with the file's name); steps are read up to the first that cannot be: the end frame, a
// partial frame at the end (a killed agent), a damaged frame, or a gap (steps the recorder
// could not keep). ending() says which.

#include <cstdint>
#include <istream>
#include <optional>
#include <string>
#include <vector>

#include "robosync/record/record_format.hpp"

namespace eprosima::fastcdr {
class Cdr;
}

namespace robosync::record {

class RecordReader {
 public:
  enum class Ending {
    None,       ///< not at the end yet
    End,        ///< the run's end frame: the record is whole
    Truncated,  ///< the file stops, after whole frames or within one (the agent was killed)
    Corrupt,    ///< a frame whose checksum or contents are wrong
    Gap,        ///< a step is missing (the recorder lost frames)
  };

  /// Reads the magic, the header and, where there is one, the start frame. `name` (the file)
  /// prefixes every error. Throws RecordError.
  RecordReader(std::istream& in, std::string name);

  [[nodiscard]] const RecordHeader& header() const noexcept { return header_; }
  /// Whether the run started (an agent stopped while waiting for its start has none).
  [[nodiscard]] bool started() const noexcept { return start_.has_value(); }
  /// Throws RecordError when !started().
  [[nodiscard]] const RecordStart& start() const;

  /// The next step into `frame`; false at the end (see ending()). Use one frame object for the
  /// whole record: a peer message handed Same is the one an earlier frame brought.
  bool next(StepFrame& frame);
  [[nodiscard]] Ending ending() const noexcept { return ending_; }
  /// What ended the steps, for people ("truncated within the frame after step 812 at byte ...").
  [[nodiscard]] const std::string& ending_text() const noexcept { return ending_text_; }
  [[nodiscard]] const std::optional<RecordEnd>& end() const noexcept { return end_; }
  /// Steps read so far.
  [[nodiscard]] std::uint64_t steps_read() const noexcept { return steps_read_; }
  [[nodiscard]] const std::string& name() const noexcept { return name_; }

 private:
  /// Reads one frame's payload into payload_; false at a clean end of file. Sets ending_ on a
  /// partial or damaged frame.
  bool read_frame(std::size_t& size);
  void stop(Ending e, std::string text);
  void decode_step(eprosima::fastcdr::Cdr& c, std::size_t size, StepFrame& f);

  std::istream& in_;
  std::string name_;
  std::uint64_t offset_ = 0;
  std::vector<char> payload_;
  RecordHeader header_;
  std::optional<RecordStart> start_;
  std::optional<RecordEnd> end_;
  Ending ending_ = Ending::None;
  std::string ending_text_;
  std::uint64_t steps_read_ = 0;
  std::int64_t last_step_ = 0;
  bool desired_seen_ = false;
  std::vector<char> peer_seen_;
};

[[nodiscard]] const char* to_string(RecordReader::Ending e) noexcept;

}  // namespace robosync::record
