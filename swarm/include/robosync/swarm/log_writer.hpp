#pragma once

// A log file a control loop writes to (a robot's CSV): a full or failing disk must never stop or
// crash the loop (docs/hardening.md, "A full disk"). Rows go into a preallocated chunk the loop
// owns; a full chunk is handed to a writer thread (Background) or written by the caller
// (Inline, for `robosync sim`, which has no loop to protect but must not abort either). A write
// that fails is reported once (path and errno), the rows it held are counted as lost, and the
// file is cut back to its last whole row, so what was written stays a readable CSV; later chunks
// are tried again (the disk may have room again).

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <mutex>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

namespace robosync::swarm {

class LogWriter {
 public:
  enum class Mode { Inline, Background };
  struct Health {
    std::uint64_t rows_written = 0;
    std::uint64_t rows_lost = 0;
    int first_errno = 0;      ///< 0: every write succeeded
    std::string first_error;  ///< "PATH: strerror (errno N)" of the first failure
  };

  /// Work on a chunk before it is written, in the thread that writes it (the writer's in
  /// Background mode): (bytes, size, the file offset they go to). An agent record computes its
  /// frames' checksums here, off the control thread.
  using BeforeWrite = std::function<void(char*, std::size_t, std::uint64_t)>;

  /// Creates (or truncates) `path`. Throws std::runtime_error naming it and the reason when it
  /// cannot: before a run, where a clear error is worth more than a run without its log.
  LogWriter(std::filesystem::path path, Mode mode, std::size_t chunk_bytes = 256 * 1024, BeforeWrite before_write = {});
  ~LogWriter();
  LogWriter(const LogWriter&) = delete;
  LogWriter& operator=(const LogWriter&) = delete;

  /// Appends one whole row (or the header: `counts` false). Never throws and never waits for the
  /// disk: in Background mode, when the chunk is full and the writer is still busy with the last
  /// one, the row is dropped and counted. No allocation once constructed.
  void append(std::string_view row, bool counts = true) noexcept;
  /// Hands what is buffered to the writer (Background) or writes it (Inline); never blocks in
  /// Background mode (a busy writer: the rows wait for the next flush).
  void flush() noexcept;
  /// Writes everything still buffered and stops the writer thread (waits for it): the end of a run.
  void close() noexcept;
  [[nodiscard]] Health health() const;
  [[nodiscard]] const std::filesystem::path& path() const noexcept { return path_; }

 private:
  struct Chunk {
    std::vector<char> bytes;
    std::size_t size = 0;
    std::uint64_t rows = 0;
  };
  void write_chunk(Chunk& c) noexcept;  // the writer's (or, Inline, the caller's) thread
  bool hand_over() noexcept;            // Background: front_ to pending_ if the writer is free
  void run() noexcept;

  std::filesystem::path path_;
  Mode mode_;
  BeforeWrite before_write_;
  int fd_ = -1;
  std::uint64_t offset_ = 0;  // bytes written whole: the file is cut back to here after a failure
  Chunk front_;               // the loop's
  Chunk pending_;             // the writer's, while pending_busy_
  std::atomic<bool> pending_busy_{false};
  std::atomic<bool> stopping_{false};
  std::mutex mutex_;
  std::condition_variable wake_;
  std::thread writer_;
  std::atomic<std::uint64_t> rows_written_{0};
  std::atomic<std::uint64_t> rows_lost_{0};
  std::atomic<int> first_errno_{0};
  mutable std::mutex error_mutex_;
  std::string first_error_;
  bool closed_ = false;
};

/// Takes `bytes` of disk space now for a file `path` written at the end of a run (a run's JSON,
/// coordinator.json, summary.json), so it fits on a disk that fills up during the run: a hidden
/// file beside it, `.<name>.reserve` (posix_fallocate). False when the disk has not that much.
bool reserve_file(const std::filesystem::path& path, std::size_t bytes);
/// Writes `text` to `path`: into its reserve_file() space where there is one (in place, cut to
/// size, then renamed over `path`: atomic, and a reader never sees a half-written file), else
/// directly. Returns an empty string, or the reason it failed ("PATH: strerror (errno N)").
std::string write_reserved(const std::filesystem::path& path, std::string_view text);
/// The hidden file reserve_file() makes for `path`.
[[nodiscard]] std::filesystem::path reserve_path(const std::filesystem::path& path);

}  // namespace robosync::swarm
