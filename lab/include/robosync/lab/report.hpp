#pragma once

// `robosync report DIR`: one self-contained HTML page (figures embedded as base64 PNG) and a
// Markdown summary of any folder that `sim`, `launch`, `experiment ...`, `latency` or `scale`
// wrote (docs/report.md).

#include <filesystem>

namespace robosync::lab {

struct ReportFiles {
  std::filesystem::path html;
  std::filesystem::path markdown;
};

/// Reads DIR/summary.json (required) and whatever else the run left (per-robot CSV and JSON,
/// PNG figures); writes DIR/report.html and DIR/report.md (and DIR/report_torques.png for a run
/// with per-robot CSVs, when gnuplot is there). Throws std::runtime_error naming the file when
/// DIR holds no readable summary.json.
ReportFiles write_report(const std::filesystem::path& dir);

}  // namespace robosync::lab
