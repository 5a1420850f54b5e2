#!/usr/bin/env bash
# Sets up what is missing, builds with warnings as errors, and runs the whole test suite (ctest);
# then builds the unit tests under AddressSanitizer + UndefinedBehaviorSanitizer (the debug
# preset) and runs them (label unit). ROBOSYNC_SANITIZERS=0 skips that second stage.
set -euo pipefail
cd "$(dirname "$0")/.."

bash scripts/setup.sh
cmake --preset ci
cmake --build --preset ci -j "$(nproc)"
if ! ctest --preset ci -j "$(nproc)" "$@"; then
  # Why each failed, last, where a log seen only in its tail still shows it.
  echo "test.sh: the failed tests' assertions:"
  bash scripts/ctest_failures.sh build/ci || true
  exit 8
fi

if [[ ${ROBOSYNC_SANITIZERS:-1} != 0 ]]; then
  # Only the unit-test executables (and what they link): the process tests would also work, but
  # Fast DDS and Cyclone DDS themselves are not instrumented, and a 1 kHz loop under ASan would
  # test the machine rather than the code. The *_no_allocation_test executables are left out:
  # they interpose malloc themselves, which ASan must own (they run in the ci build above).
  # The swarm loader is left out too, to keep the stage's cost modest (it pulls in the whole
  # cli library): it runs under ASan + UBSan in its fuzz target instead. Measured cost:
  # docs/hardening.md.
  started=$(date +%s)
  cmake --preset debug
  cmake --build --preset debug -j "$(nproc)" --target plants_test control_test transport_test agent_test record_test
  if ! ctest --preset debug -L unit -j "$(nproc)"; then
    echo "test.sh: the failed tests' assertions (ASan + UBSan):"
    bash scripts/ctest_failures.sh build/debug || true
    exit 8
  fi

  echo "test.sh: ASan + UBSan unit tests passed in $(( $(date +%s) - started )) s"
fi
