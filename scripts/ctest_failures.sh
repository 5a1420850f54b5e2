#!/usr/bin/env bash
# Prints, for every test that failed in a build directory's last ctest run, its name and the
# assertion lines of its output (GoogleTest's "file:line: Failure" and the lines after it), a
# bounded digest a test run can end with: on a machine whose log is only seen in part (CI),
# ctest's list of failed names says nothing of why.
#
#   scripts/ctest_failures.sh BUILD_DIR [LINES_PER_TEST]
set -euo pipefail
log=${1:?usage: ctest_failures.sh BUILD_DIR [LINES_PER_TEST]}/Testing/Temporary/LastTest.log
per_test=${2:-24}
[[ -f $log ]] || { echo "ctest_failures.sh: no $log" >&2; exit 1; }
awk -v max="$per_test" '
  function flush() {
    if (name != "" && failed) {
      print "=== " name
      if (n == 0) print "  (no assertion line: see the log; a crash, a timeout or a skip)"
      for (i = 1; i <= n && i <= max; ++i) print "  " substr(buf[i], 1, 400)
      if (n > max) print "  ... " (n - max) " more lines"
    }
    name = ""; failed = 0; n = 0; after = 0
  }
  /^[0-9]+\/[0-9]+ Testing: / { flush(); name = $0; sub(/^[0-9]+\/[0-9]+ Testing: /, "", name); next }
  /^Test Failed|^Test Time Out|^Test Subprocess aborted|^Test Exception/ { failed = 1; next }
  /^"[^"]*" end time:/ { flush(); next }
  /^<end of output>$/ { after = 0; next }
  name != "" {
    if ($0 ~ /: Failure$/ || $0 ~ /Timeout|timed out|Segmentation|Aborted|terminate called/) { buf[++n] = $0; after = 6; next }
    if (after > 0) { buf[++n] = $0; --after }
  }
  END { flush() }
' "$log"
