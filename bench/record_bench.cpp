// What recording costs a control step (docs/record.md): one period of three PD+ agents on an
// impaired in-process network, the first agent stepping with and without a Recorder, the append
// of its frame to a background LogWriter (what robosync-agent adds on the loop's thread), and
// the frame's checksum (the writer thread's, with the write itself). Run: robosync_bench_record --benchmark_repetitions=7
#include <benchmark/benchmark.h>

#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <thread>

#include "robosync/swarm/log_writer.hpp"
#include "support/recording_swarm.hpp"

namespace {

using robosync::record::test::RecordingSwarm;

void BM_Period(benchmark::State& state) {
  RecordingSwarm s(state.range(0) != 0);
  long k = 0;
  for (; k < 500; ++k) (void)s.period(k);  // warm-up: the network's pools reach their size
  std::size_t bytes = 0;
  for (auto _ : state) {
    const auto frame = s.period(k++);
    bytes += frame.size();
    benchmark::DoNotOptimize(frame.data());
  }
  state.counters["frame_bytes"] = benchmark::Counter(static_cast<double>(bytes), benchmark::Counter::kAvgIterations);
}
BENCHMARK(BM_Period)->Arg(0)->Arg(1)->ArgName("record");

/// The loop's side of writing a frame: its copy into the chunk the loop owns (the writer thread
/// is given the time to keep up that it has at 1 kHz: no frame is dropped).
void BM_FrameAppend(benchmark::State& state) {
  RecordingSwarm s(true);
  long k = 0;
  for (; k < 500; ++k) (void)s.period(k);
  const std::string frame(s.period(k));
  const auto file = std::filesystem::temp_directory_path() / ("robosync-bench-record-" + std::to_string(::getpid()) + ".rec");
  robosync::swarm::LogWriter out(file, robosync::swarm::LogWriter::Mode::Background, 1024 * 1024,
                                 &robosync::record::Recorder::seal_frames);
  std::uint64_t n = 0;
  for (auto _ : state) {
    out.append(frame);
    if (++n % 100 == 0) {
      // robosync-agent hands frames over every status period (100 frames at 1 kHz); here the
      // clock stops until the writer has them on disk.
      state.PauseTiming();
      out.flush();
      while (out.health().rows_written + out.health().rows_lost < n) std::this_thread::sleep_for(std::chrono::microseconds(50));
      state.ResumeTiming();
    }
  }
  out.close();
  state.counters["frames_lost"] = static_cast<double>(out.health().rows_lost);
  std::filesystem::remove(file);
}
BENCHMARK(BM_FrameAppend)->Iterations(100000);  // each 100 wait for the writer: a bounded count

/// The writer thread's side: a frame's CRC-32 before it is written.
void BM_FrameSeal(benchmark::State& state) {
  RecordingSwarm s(true);
  long k = 0;
  for (; k < 500; ++k) (void)s.period(k);
  std::string frame(s.period(k));
  for (auto _ : state) {
    robosync::record::Recorder::seal_frames(frame.data(), frame.size(), 1);
    benchmark::DoNotOptimize(frame.data());
  }
  state.counters["frame_bytes"] = static_cast<double>(frame.size());
}
BENCHMARK(BM_FrameSeal);

}  // namespace

BENCHMARK_MAIN();
