#include <fstream>
#include <iostream>
#include <memory>
#include <stdexcept>
#include <string>

#include "commands.hpp"
#include "robosync/ros2/urdf.hpp"
#include "robosync/swarm/swarm_spec.hpp"

namespace robosync::cli::commands {

void add_urdf(CLI::App& app, Result& result) {
  auto file = std::make_shared<std::string>();
  auto robot = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>();
  auto* cmd = app.add_subcommand(
      "urdf", "print a robot's URDF, made from its plant and limits (frames prefixed '<robot>/'; docs/ros2.md)");
  cmd->add_option("swarm", *file, "swarm YAML file")->required()->check(CLI::ExistingFile);
  cmd->add_option("--robot", *robot, "robot id")->required();
  cmd->add_option("--out", *out, "write it to this file instead of standard output");
  cmd->callback([file, robot, out, &result] {
    const swarm::SwarmSpec s = swarm::load_swarm_file(*file);
    for (std::size_t i = 0; i < s.robots.size(); ++i) {
      if (s.robots[i].id != *robot) continue;
      const std::string xml = ros2::robot_urdf(s.robots[i], s.ros2_joint_names(static_cast<int>(i)));
      if (out->empty()) {
        std::cout << xml;
      } else if (!(std::ofstream(*out) << xml)) {
        throw std::runtime_error("cannot write " + *out);
      }
      result.exit_code = 0;
      return;
    }
    std::string ids;
    for (const auto& r : s.robots) ids += (ids.empty() ? "" : ", ") + r.id;
    std::cerr << *file << ": no robot '" << *robot << "' (the swarm's robots: " << ids << ")\n";
    result.exit_code = 2;
  });
}

}  // namespace robosync::cli::commands
