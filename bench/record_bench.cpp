// What recording costs a control step (docs/record.md): one period of three PD+ agents on an
// impaired in-process network, the first agent stepping with and without a Recorder, and the
// append of its frame to a background LogWriter (what robosync-agent adds on the loop's thread;
// the write itself is the writer thread's). Run: robosync_bench_record --benchmark_repetitions=7
#include <benchmark/benchmark.h>

#include <unistd.h>

#include <filesystem>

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

void BM_FrameAppend(benchmark::State& state) {
  RecordingSwarm s(true);
  long k = 0;
  for (; k < 500; ++k) (void)s.period(k);
  const std::string frame(s.period(k));
  const auto file = std::filesystem::temp_directory_path() / ("robosync-bench-record-" + std::to_string(::getpid()) + ".rec");
  robosync::swarm::LogWriter out(file, robosync::swarm::LogWriter::Mode::Background, 1024 * 1024);
  std::uint64_t n = 0;
  for (auto _ : state) {
    out.append(frame);
    if (++n % 100 == 0) out.flush();  // robosync-agent hands frames over every status period
  }
  out.close();
  state.counters["frames_lost"] = static_cast<double>(out.health().rows_lost);
  std::filesystem::remove(file);
}
BENCHMARK(BM_FrameAppend);

}  // namespace

BENCHMARK_MAIN();
