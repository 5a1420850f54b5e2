#!/usr/bin/env bash
# Runs the libFuzzer targets of tests/fuzz/ for a bounded time each, on a scratch copy of the
# seed corpus in tests/fuzz/corpus/<target>/ (the repository's corpus is left as it is), after
# replaying every input in tests/fuzz/regressions/<target>/ (past findings).
#
#   scripts/fuzz.sh [--seconds N | --runs N] [--target T] [--build-dir DIR] [--keep DIR]
#
# Targets (tests/fuzz/fuzz_<T>.cpp): swarm_loader, peer_samples, ros2_trajectory, security_files.
# --seconds   per target (default 30)
# --runs      instead: this many executions per target (a campaign: --runs 1000000), with a
#             progress line a minute. A campaign checks for leaks once at the end, replaying
#             the grown corpus with LeakSanitizer on, not after every input: LSan's scan after
#             each input whose allocations do not balance (OpenSSL's caches) made
#             security_files four times slower
# --build-dir where the fuzz project is built (default build/fuzz; configured with clang++-14
#             and built here when it has no fuzzers yet; the ci preset builds it as well)
# --keep      keep the grown corpus in DIR/<target>/ (e.g. to add interesting inputs to the seeds)
#
# Prints, per target, runs, exec/s, coverage (edges) and corpus size, and a table of them at the
# end (also in DIR/summary.tsv with --keep); exits non-zero on a finding, with
# the reproducer's path: copy it into tests/fuzz/regressions/<target>/, fix the bug, and the
# unit test replaying that folder (label unit) keeps it fixed.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD

seconds=30
runs=""
targets=(swarm_loader peer_samples ros2_trajectory security_files record)
build=build/fuzz
keep=""
while (($#)); do
  case $1 in
    --seconds) seconds=$2; shift 2 ;;
    --runs) runs=$2; shift 2 ;;
    --target) targets=("$2"); shift 2 ;;
    --build-dir) build=$2; shift 2 ;;
    --keep) keep=$2; shift 2 ;;
    *) echo "fuzz.sh: unknown argument '$1' (see the header of $0)" >&2; exit 2 ;;
  esac
done

missing=0
for t in "${targets[@]}"; do [[ -x $build/fuzz_$t ]] || missing=1; done
if ((missing)); then
  command -v clang++-14 >/dev/null || { echo "fuzz.sh: clang++-14 missing (scripts/setup.sh installs clang-14)" >&2; exit 1; }
  cmake -S tests/fuzz -B "$build" -G Ninja -DCMAKE_CXX_COMPILER=clang++-14 >/dev/null
  cmake --build "$build" -j 2
fi

declare -A max_len=([swarm_loader]=8192 [peer_samples]=2048 [ros2_trajectory]=1024 [security_files]=4096 [record]=16384)
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
status=0
table=()
for t in "${targets[@]}"; do
  bin=$build/fuzz_$t
  [[ -x $bin ]] || { echo "fuzz.sh: no $bin" >&2; exit 1; }
  artifacts=$build/artifacts/$t
  mkdir -p "$artifacts" "$scratch/$t"
  regressions=(tests/fuzz/regressions/$t/*)
  if [[ -e ${regressions[0]} ]]; then
    "$bin" "${regressions[@]}" >"$scratch/$t.replay.log" 2>&1 ||
      { echo "fuzz: $t: a past finding in tests/fuzz/regressions/$t/ fails again:"; tail -30 "$scratch/$t.replay.log"; status=1; continue; }
  fi
  # -timeout: one input taking that long is a finding too (a hang); -rss_limit_mb: so is a blow-up.
  # A campaign's hang limit is 60 s, not 10: libFuzzer's alarm is wall-clock, and a campaign runs
  # niced beside other work (a 0.6 s input was once reported as a 10 s hang at load 15).
  if [[ -n $runs ]]; then budget=(-runs="$runs" -detect_leaks=0 -timeout=60); else budget=(-max_total_time="$seconds" -timeout=10); fi
  started=$(date +%s)
  "$bin" "$scratch/$t" "tests/fuzz/corpus/$t" "${budget[@]}" -max_len="${max_len[$t]}" \
      -rss_limit_mb=2048 -print_final_stats=1 -artifact_prefix="$artifacts/" >"$scratch/$t.log" 2>&1 &
  pid=$!
  if [[ -n $runs ]]; then
    # A campaign runs for many minutes: say where it is.
    while kill -0 $pid 2>/dev/null; do
      for _ in $(seq 60); do kill -0 $pid 2>/dev/null && sleep 1; done
      kill -0 $pid 2>/dev/null || break
      last=$(grep -oE '^#[0-9]+.*cov: [0-9]+' "$scratch/$t.log" | tail -1 | cut -d' ' -f1,2,3,4)
      echo "fuzz: $t: $(( $(date +%s) - started )) s: ${last:-starting}"
    done
  fi
  ok=0
  wait $pid && ok=1
  elapsed=$(( $(date +%s) - started ))  # the fuzzing, not the leak check after it
  if ((ok)) && [[ -n $runs ]]; then
    # The deferred leak check: every input of the grown corpus and the seeds, once, LSan on.
    mapfile -t inputs < <(find "$scratch/$t" "tests/fuzz/corpus/$t" -type f)
    if ! "$bin" -detect_leaks=1 -artifact_prefix="$artifacts/" "${inputs[@]}" >"$scratch/$t.leaks.log" 2>&1; then
      ok=0
      cat "$scratch/$t.leaks.log" >>"$scratch/$t.log"
    fi
  fi
  if ((ok)); then
    done_runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$scratch/$t.log")
    cov=$(grep -o 'cov: [0-9]*' "$scratch/$t.log" | tail -1 | cut -d' ' -f2)
    files=$(find "$scratch/$t" -type f | wc -l)
    echo "fuzz: $t: ${done_runs:-?} runs in ${elapsed} s ($(( ${done_runs:-0} / (elapsed > 0 ? elapsed : 1) )) exec/s), coverage ${cov:-?} edges, corpus +$files inputs, no finding"
    table+=("$t	${done_runs:-?}	${elapsed}	$(( ${done_runs:-0} / (elapsed > 0 ? elapsed : 1) ))	${cov:-?}	$files")
  else
    echo "fuzz: $t: FINDING (reproducer in $artifacts/):"
    grep -E 'ERROR|fuzz property broken|SUMMARY|Test unit written|deadly|uncaught|terminate' "$scratch/$t.log" | head -20
    tail -40 "$scratch/$t.log"
    status=1
  fi
  if [[ -n $keep ]]; then mkdir -p "$keep/$t" && cp -n "$scratch/$t"/* "$keep/$t/" 2>/dev/null || true; fi
done
if ((${#table[@]})); then
  echo
  printf '%-16s %12s %9s %8s %15s %13s\n' target runs seconds exec/s "coverage edges" "corpus added"
  for row in "${table[@]}"; do IFS=$'\t' read -r a b c d e f <<<"$row"; printf '%-16s %12s %9s %8s %15s %13s\n' "$a" "$b" "$c" "$d" "$e" "$f"; done
  if [[ -n $keep ]]; then printf '%s\n' "target	runs	seconds	exec_per_s	coverage_edges	corpus_added" "${table[@]}" >"$keep/summary.tsv"; fi
fi
exit $status
