// The log file a control loop writes (log_writer.hpp): every row arrives when the disk takes it;
// a disk that does not (/dev/full answers every write with ENOSPC) costs counted rows, one
// report, and never an exception.

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <chrono>
#include <cstdint>

#include "robosync/swarm/log_writer.hpp"

namespace robosync::swarm {
namespace {

namespace fs = std::filesystem;

fs::path temp_file(const std::string& name) {
  return fs::temp_directory_path() / ("robosync-log-writer-" + name + "-" + std::to_string(::getpid()));
}

std::string slurp(const fs::path& f) {
  std::ifstream in(f);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

/// 100 bytes, whatever k (< 100000).
std::string row(int k) {
  const std::string n = std::to_string(k);
  return "row " + std::string(5 - n.size(), '0') + n + std::string(90, '.') + "\n";
}

TEST(LogWriter, BackgroundWritesEveryRowInOrderWhenTheDiskTakesThem) {
  const auto f = temp_file("all");
  {
    LogWriter w(f, LogWriter::Mode::Background, 4096);  // many hand-overs
    w.append("header\n", false);
    // Every tenth row, the test waits until the writer has taken what was handed over (a disk
    // that keeps up), so that no row is dropped whatever the machine's load: a fixed pace is not
    // enough on a loaded 2-core machine, where the writer thread can go unscheduled for
    // milliseconds (28 rows lost in CI). The burst test below covers a writer that does not.
    for (int k = 0; k < 5000; ++k) {
      w.append(row(k));
      if (k % 10 != 9) continue;
      const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
      while (w.health().rows_written < static_cast<std::uint64_t>(k + 1) &&
             std::chrono::steady_clock::now() < deadline) {
        w.flush();  // a busy writer leaves the rows in front: hand them over again
        std::this_thread::sleep_for(std::chrono::microseconds(50));
      }
    }
    w.close();
    EXPECT_EQ(w.health().rows_written, 5000U);
    EXPECT_EQ(w.health().rows_lost, 0U);
    EXPECT_EQ(w.health().first_errno, 0);
  }
  const std::string text = slurp(f);
  EXPECT_EQ(text.rfind("header\n", 0), 0U);
  std::istringstream lines(text.substr(7));
  std::string line;
  int last = -1;
  while (std::getline(lines, line)) {
    const int k = std::stoi(line.substr(4));
    EXPECT_GT(k, last);
    EXPECT_EQ(line + "\n", row(k));
    last = k;
  }
  EXPECT_EQ(last, 4999) << "the last rows are written at close()";
  fs::remove(f);
}

TEST(LogWriter, ABurstTheWriterCannotKeepUpWithLosesWholeRowsCountedAndNeverWaits) {
  const auto f = temp_file("burst");
  LogWriter w(f, LogWriter::Mode::Background, 4096);
  for (int k = 0; k < 5000; ++k) w.append(row(k));  // as fast as memcpy: far faster than any disk hand-over
  w.close();
  const auto h = w.health();
  EXPECT_EQ(h.rows_written + h.rows_lost, 5000U);
  EXPECT_GT(h.rows_lost, 0U);
  const std::string text = slurp(f);
  EXPECT_EQ(text.size() % row(0).size(), 0U) << "whole rows only";
  EXPECT_EQ(text.size() / row(0).size(), h.rows_written);
  fs::remove(f);
}

TEST(LogWriter, AFullDiskCostsCountedRowsAndOneReportNeverAnException) {
  for (const auto mode : {LogWriter::Mode::Background, LogWriter::Mode::Inline}) {
    LogWriter w("/dev/full", mode, 1024);
    for (int k = 0; k < 200; ++k) {
      w.append(row(k));
      w.flush();
    }
    w.close();
    const auto h = w.health();
    EXPECT_EQ(h.rows_written, 0U);
    EXPECT_EQ(h.rows_lost, 200U);
    EXPECT_EQ(h.first_errno, ENOSPC);
    EXPECT_EQ(h.first_error, "/dev/full: No space left on device (errno 28)");
  }
}

TEST(LogWriter, AFileThatCannotBeCreatedIsRefusedNamingIt) {
  try {
    LogWriter w("/nonexistent-robosync-dir/arm1.csv", LogWriter::Mode::Background);
    FAIL() << "created";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent-robosync-dir/arm1.csv: No such file or directory"), std::string::npos)
        << e.what();
  }
}

TEST(LogWriter, AReservedFileIsWrittenIntoItsSpaceAndAppearsWhole) {
  const auto f = temp_file("reserved.json");
  ASSERT_TRUE(reserve_file(f, 64 * 1024));
  EXPECT_EQ(fs::file_size(reserve_path(f)), 64U * 1024);
  EXPECT_FALSE(fs::exists(f)) << "the file appears only when written";
  EXPECT_EQ(write_reserved(f, "{\"last\": 2}\n"), "");
  EXPECT_EQ(slurp(f), "{\"last\": 2}\n");
  EXPECT_FALSE(fs::exists(reserve_path(f))) << "the reserve became the file";
  EXPECT_EQ(write_reserved(f, "{}\n"), "") << "without a reserve: written directly";
  EXPECT_EQ(slurp(f), "{}\n");
  EXPECT_NE(write_reserved("/nonexistent-robosync-dir/x.json", "{}"), "");
  EXPECT_FALSE(reserve_file("/nonexistent-robosync-dir/x.json", 1024));
  fs::remove(f);
}

}  // namespace
}  // namespace robosync::swarm
