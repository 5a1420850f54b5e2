#pragma once

// Reading robosync's state CSV (<id>.csv, docs/swarm-file.md) back in tests.

#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace robosync::test_support {

/// Rows of a robosync state CSV: column name -> values, every row.
inline std::map<std::string, std::vector<double>> read_csv(const std::filesystem::path& f) {
  std::ifstream in(f);
  std::string line;
  std::getline(in, line);
  std::vector<std::string> names;
  std::stringstream hs(line);
  for (std::string c; std::getline(hs, c, ',');) names.push_back(c);
  std::map<std::string, std::vector<double>> cols;
  while (std::getline(in, line)) {
    std::stringstream ls(line);
    std::size_t i = 0;
    for (std::string c; std::getline(ls, c, ',') && i < names.size(); ++i) cols[names[i]].push_back(std::stod(c));
  }
  return cols;
}

}  // namespace robosync::test_support
