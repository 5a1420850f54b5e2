#include "robosync/swarm/log_writer.hpp"

#include <fcntl.h>
#include <pthread.h>
#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <chrono>
#include <cstring>
#include <stdexcept>

namespace robosync::swarm {

namespace {

std::string describe_errno(const std::filesystem::path& path, int e) {
  return fmt::format("{}: {} (errno {})", path.string(), std::strerror(e), e);
}

/// pwrite of all of [data, data + n) at `offset`; 0 or the errno of the failure.
int write_all(int fd, const char* data, std::size_t n, std::uint64_t offset) noexcept {
  while (n > 0) {
    const ssize_t w = ::pwrite(fd, data, n, static_cast<off_t>(offset));
    if (w < 0) {
      if (errno == EINTR) continue;
      return errno;
    }
    if (w == 0) return ENOSPC;
    data += w;
    n -= static_cast<std::size_t>(w);
    offset += static_cast<std::uint64_t>(w);
  }
  return 0;
}

}  // namespace

LogWriter::LogWriter(std::filesystem::path path, Mode mode, std::size_t chunk_bytes, BeforeWrite before_write)
    : path_(std::move(path)), mode_(mode), before_write_(std::move(before_write)) {
  fd_ = ::open(path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd_ < 0) throw std::runtime_error("cannot write " + describe_errno(path_, errno));
  front_.bytes.resize(chunk_bytes);
  // Inline mode writes the front chunk itself: a second chunk would be 256 KiB per robot for
  // nothing (256 MiB, and a memset of it, in a sim of 1,000 arms).
  if (mode_ == Mode::Background) pending_.bytes.resize(chunk_bytes);
  if (mode_ == Mode::Background) writer_ = std::thread([this] { run(); });
}

LogWriter::~LogWriter() { close(); }

void LogWriter::append(std::string_view row, bool counts) noexcept {
  if (front_.size + row.size() > front_.bytes.size()) {
    flush();
    if (front_.size + row.size() > front_.bytes.size()) {
      // The writer is still busy with the last chunk (a slow or hung disk): drop, never wait.
      if (counts) rows_lost_.fetch_add(1, std::memory_order_relaxed);
      return;
    }
  }
  std::memcpy(front_.bytes.data() + front_.size, row.data(), row.size());
  front_.size += row.size();
  if (counts) ++front_.rows;
}

void LogWriter::flush() noexcept {
  if (front_.size == 0) return;
  if (mode_ == Mode::Inline) {
    write_chunk(front_);
    return;
  }
  (void)hand_over();
}

bool LogWriter::hand_over() noexcept {
  if (pending_busy_.load(std::memory_order_acquire)) return false;
  std::swap(front_, pending_);  // the vectors' buffers change hands: no allocation
  front_.size = 0;
  front_.rows = 0;
  pending_busy_.store(true, std::memory_order_release);
  wake_.notify_one();
  return true;
}

void LogWriter::run() noexcept {
  // Named, so that the agent JSON's context_switches (from /proc/self/task/*/comm) tells it apart.
  (void)pthread_setname_np(pthread_self(), "rs-log");
  while (true) {
    {
      std::unique_lock lock(mutex_);
      // A bounded wait: the loop notifies without the lock (it never takes it), so a wake-up
      // may be missed; the writer then looks again 20 ms later.
      wake_.wait_for(lock, std::chrono::milliseconds(20), [&] {
        return pending_busy_.load(std::memory_order_acquire) || stopping_.load(std::memory_order_acquire);
      });
    }
    if (pending_busy_.load(std::memory_order_acquire)) {
      write_chunk(pending_);
      pending_busy_.store(false, std::memory_order_release);
    } else if (stopping_.load(std::memory_order_acquire)) {
      return;
    }
  }
}

void LogWriter::write_chunk(Chunk& c) noexcept {
  if (before_write_ && c.size > 0) before_write_(c.bytes.data(), c.size, offset_);
  const int e = write_all(fd_, c.bytes.data(), c.size, offset_);
  if (e == 0) {
    offset_ += c.size;
    rows_written_.fetch_add(c.rows, std::memory_order_relaxed);
  } else {
    // Keep the file a CSV of whole rows: cut what part of the chunk went out.
    if (::ftruncate(fd_, static_cast<off_t>(offset_)) != 0) {
      // Nothing more to do: the rows are counted lost below either way.
    }
    rows_lost_.fetch_add(c.rows, std::memory_order_relaxed);
    int expected = 0;
    if (first_errno_.compare_exchange_strong(expected, e)) {
      const std::string what = describe_errno(path_, e);
      {
        std::lock_guard lock(error_mutex_);
        first_error_ = what;
      }
      spdlog::error("cannot write {}: the control loop goes on; rows that cannot be written are counted (log.rows_lost "
                    "in the run's JSON) and the file is kept whole up to the last row written",
                    what);
    }
  }
  c.size = 0;
  c.rows = 0;
}

void LogWriter::close() noexcept {
  if (closed_) return;
  closed_ = true;
  if (mode_ == Mode::Background) {
    // The end of the run: waiting is allowed now.
    while (front_.size > 0) {
      if (!hand_over()) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    while (pending_busy_.load(std::memory_order_acquire)) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    stopping_.store(true, std::memory_order_release);
    wake_.notify_one();
    if (writer_.joinable()) writer_.join();
  } else {
    flush();
  }
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

LogWriter::Health LogWriter::health() const {
  Health h;
  h.rows_written = rows_written_.load(std::memory_order_relaxed);
  h.rows_lost = rows_lost_.load(std::memory_order_relaxed);
  h.first_errno = first_errno_.load(std::memory_order_relaxed);
  std::lock_guard lock(error_mutex_);
  h.first_error = first_error_;
  return h;
}

std::filesystem::path reserve_path(const std::filesystem::path& path) {
  return path.parent_path() / ("." + path.filename().string() + ".reserve");
}

bool reserve_file(const std::filesystem::path& path, std::size_t bytes) {
  const auto reserve = reserve_path(path);
  const int fd = ::open(reserve.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) return false;
  const bool ok = ::posix_fallocate(fd, 0, static_cast<off_t>(bytes)) == 0;
  ::close(fd);
  if (!ok) std::filesystem::remove(reserve);
  return ok;
}

std::string write_reserved(const std::filesystem::path& path, std::string_view text) {
  const auto reserve = reserve_path(path);
  const bool reserved = std::filesystem::exists(reserve);
  const auto& target = reserved ? reserve : path;
  // No O_TRUNC on the reserve: its blocks are overwritten in place, then the rest is cut off.
  const int fd = ::open(target.c_str(), O_WRONLY | O_CREAT | O_CLOEXEC | (reserved ? 0 : O_TRUNC), 0644);
  if (fd < 0) return describe_errno(path, errno);
  int e = write_all(fd, text.data(), text.size(), 0);
  if (e == 0 && ::ftruncate(fd, static_cast<off_t>(text.size())) != 0) e = errno;
  ::close(fd);
  if (e != 0) return describe_errno(path, e);
  if (reserved && std::rename(reserve.c_str(), path.c_str()) != 0) return describe_errno(path, errno);
  return {};
}

}  // namespace robosync::swarm
