// robosync report DIR: one HTML page and one Markdown summary of a run or experiment folder.
#include <iostream>
#include <memory>

#include "commands.hpp"
#include "robosync/lab/report.hpp"

namespace robosync::cli::commands {

using namespace lab;

void add_report(CLI::App& app, Result& result) {
  auto dir = std::make_shared<std::string>();
  auto* cmd = app.add_subcommand("report", "turn a run or experiment folder into DIR/report.html (self-contained) and DIR/report.md");
  cmd->add_option("dir", *dir, "folder written by sim, launch, experiment, latency or scale")->required()->check(CLI::ExistingDirectory);
  cmd->callback([dir, &result] {
    const auto files = write_report(*dir);
    std::cout << "report: " << std::filesystem::absolute(files.html).string() << " and "
              << std::filesystem::absolute(files.markdown).string() << "\n";
    result.exit_code = 0;
  });
}

}  // namespace robosync::cli::commands
