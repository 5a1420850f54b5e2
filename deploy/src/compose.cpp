// `robosync compose`: planning a swarm's containers and writing its compose and swarm files.
#include "robosync/deploy/compose.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <cstdint>
#include <sstream>
#include <stdexcept>

namespace robosync::deploy {

using namespace swarm;

namespace {

std::string ipv4_text(std::uint32_t a) {
  return std::to_string(a >> 24U) + "." + std::to_string((a >> 16U) & 255U) + "." + std::to_string((a >> 8U) & 255U) + "." +
         std::to_string(a & 255U);
}

/// "a.b.c.d/n" -> (network address, n). Throws std::invalid_argument naming what is wrong.
std::pair<std::uint32_t, int> parse_subnet(const std::string& text) {
  const auto bad = [&](const std::string& why) {
    return std::invalid_argument("compose: --subnet '" + text + "': " + why + " (expected an IPv4 subnet a.b.c.d/n, n in 8..29)");
  };
  const auto slash = text.find('/');
  if (slash == std::string::npos) throw bad("no /prefix length");
  std::uint32_t address = 0;
  std::istringstream in(text.substr(0, slash));
  for (int i = 0; i < 4; ++i) {
    std::string part;
    if (!std::getline(in, part, '.') || part.empty() || part.size() > 3 ||
        !std::all_of(part.begin(), part.end(), [](unsigned char c) { return std::isdigit(c) != 0; })) {
      throw bad("the address needs four decimal parts");
    }
    const int v = std::stoi(part);
    if (v > 255) throw bad("part " + part + " exceeds 255");
    address = (address << 8U) | static_cast<std::uint32_t>(v);
  }
  if (std::string rest; std::getline(in, rest)) throw bad("the address has more than four parts");
  const std::string prefix_text = text.substr(slash + 1);
  if (prefix_text.empty() || prefix_text.size() > 2 ||
      !std::all_of(prefix_text.begin(), prefix_text.end(), [](unsigned char c) { return std::isdigit(c) != 0; })) {
    throw bad("the prefix length is not a number");
  }
  const int prefix = std::stoi(prefix_text);
  if (prefix < 8 || prefix > 29) throw bad("prefix length " + prefix_text + " is outside 8..29");
  const std::uint32_t mask = ~0U << static_cast<unsigned>(32 - prefix);
  return {address & mask, prefix};
}

}  // namespace

const ComposeHost& ComposePlan::host(const std::string& service) const {
  const auto it = std::find_if(hosts.begin(), hosts.end(), [&](const ComposeHost& h) { return h.service == service; });
  if (it == hosts.end()) throw std::out_of_range("compose: no service '" + service + "' in project " + project);
  return *it;
}

std::string compose_project_name(const std::string& swarm_name) {
  std::string out;
  for (const unsigned char c : swarm_name) {
    if (std::isalnum(c) != 0) {
      out += static_cast<char>(std::tolower(c));
    } else if (c == '-' || c == '_') {
      out += static_cast<char>(c);
    } else {
      out += '-';
    }
  }
  while (!out.empty() && std::isalnum(static_cast<unsigned char>(out.front())) == 0) out.erase(out.begin());
  return out.empty() ? "robosync" : out;
}

ComposePlan plan_compose(const SwarmSpec& spec, const ComposeOptions& options) {
  ComposePlan plan;
  plan.project = options.project.empty() ? compose_project_name(spec.name) : options.project;
  if (plan.project != compose_project_name(plan.project)) {
    throw std::invalid_argument("compose: project name '" + plan.project + "' is not a valid compose project name (lower-case letters, "
                                "digits, '-' and '_', starting with a letter or digit): try '" + compose_project_name(plan.project) + "'");
  }
  plan.network = plan.project + "-net";
  plan.domain = options.domain.value_or(spec.dds.domain);
  const auto [net, prefix] = parse_subnet(options.subnet);
  plan.subnet = ipv4_text(net) + "/" + std::to_string(prefix);
  // .0 is the network, .1 the bridge (gateway), the last the broadcast address.
  const std::uint64_t usable = (std::uint64_t{1} << static_cast<unsigned>(32 - prefix)) - 3;
  if (usable < spec.robots.size() + 1) {
    throw std::invalid_argument("compose: --subnet " + plan.subnet + " has room for " + std::to_string(usable) +
                                " containers; the swarm needs " + std::to_string(spec.robots.size() + 1) +
                                " (coordinator and one per robot): use a shorter prefix");
  }
  plan.gateway = ipv4_text(net + 1);
  plan.hosts.push_back({"coordinator", plan.project + "-coordinator", ipv4_text(net + 2), ""});
  for (std::size_t i = 0; i < spec.robots.size(); ++i) {
    const auto& id = spec.robots[i].id;
    if (spec.robots[i].plant.robot_process) {
      // Its agent would wait for a driver no container runs: say so now, not after ready_timeout.
      throw std::invalid_argument("compose: robot '" + id + "' has plant.robot_process: true, and compose starts no robot "
                                  "processes: use robosync launch, or drop robot_process and run its driver (robosync-robot "
                                  "or a real one) where the arm is (docs/hardware.md)");
    }
    if (id == "coordinator") {
      throw std::invalid_argument("compose: robot id 'coordinator' is the coordinator's service name: rename the robot");
    }
    plan.hosts.push_back({id, plan.project + "-" + id, ipv4_text(net + 3 + static_cast<std::uint32_t>(i)), id});
  }
  return plan;
}

std::string container_swarm_yaml(const std::filesystem::path& source, const ComposePlan& plan, const ComposeOptions& options) {
  YAML::Node root = YAML::LoadFile(source.string());
  const bool has_dds = root["dds"].IsDefined() && !root["dds"].IsNull();
  YAML::Node dds = has_dds ? root["dds"] : YAML::Node(YAML::NodeType::Map);
  if (!dds.IsMap()) throw std::invalid_argument("compose: " + source.string() + ": dds is not a mapping");
  dds["domain"] = plan.domain;
  // UDP only: a container has its own /dev/shm and IPC namespace, so Fast DDS shared memory
  // (which it would pick for peers it believes local) never arrives (docs/docker.md).
  dds["transports"] = "udp";
  dds["loopback_only"] = false;
  YAML::Node discovery(YAML::NodeType::Map);
  discovery["mode"] = "peers";
  for (const auto& h : plan.hosts) discovery["peers"].push_back(h.address);
  discovery["max_participant_index"] = options.max_participant_index;
  dds["discovery"] = discovery;
  // DDS Security: `robosync compose` copies the credentials next to this file (DIR/security,
  // mounted with DIR): relative, the same path serves the host's summary and every container.
  if (dds["security"].IsDefined() && dds["security"].IsMap()) dds["security"]["dir"] = "security";
  root["dds"] = dds;
  // A file that places its processes on hosts (robots[i].host): here the hosts are the containers.
  // Looked up through a const view: yaml-cpp's non-const operator[] inserts what it does not find.
  const YAML::Node& view = root;
  if (const YAML::Node c = view["coordinator"]; c.IsDefined() && c.IsMap()) root["coordinator"]["host"] = plan.hosts.front().address;
  if (const YAML::Node robots = view["robots"]; robots.IsDefined() && robots.IsSequence()) {
    for (std::size_t i = 0; i < robots.size() && i + 1 < plan.hosts.size(); ++i) {
      if (robots[i].IsMap() && robots[i]["host"].IsDefined()) root["robots"][i]["host"] = plan.hosts[i + 1].address;
    }
  }
  YAML::Emitter out;
  out << root;
  return "# Written by `robosync compose` from " + source.string() + " for project " + plan.project +
         ": dds set for containers\n# (UDP on the swarm network " + plan.subnet +
         ", unicast discovery of every container's address). Edit the source, not this copy.\n" + out.c_str() + "\n";
}

std::string compose_yaml(const SwarmSpec& spec, const ComposePlan& plan, const ComposeOptions& options,
                         const std::filesystem::path& results) {
  YAML::Emitter y;
  const std::string swarm_file = options.results_mount + "/swarm.yaml";
  y << YAML::BeginMap;
  y << YAML::Key << "version" << YAML::Value << YAML::DoubleQuoted << "2.4";
  y << YAML::Key << "services" << YAML::Value << YAML::BeginMap;
  for (std::size_t k = 0; k < plan.hosts.size(); ++k) {
    const auto& h = plan.hosts[k];
    y << YAML::Key << h.service << YAML::Value << YAML::BeginMap;
    y << YAML::Key << "image" << YAML::Value << options.image;
    y << YAML::Key << "container_name" << YAML::Value << h.container;
    y << YAML::Key << "hostname" << YAML::Value << h.service;
    if (!options.user.empty()) y << YAML::Key << "user" << YAML::Value << YAML::DoubleQuoted << options.user;
    if (!options.cgroup_parent_prefix.empty()) {
      y << YAML::Key << "cgroup_parent" << YAML::Value << options.cgroup_parent_prefix + std::to_string(k);
    }
    // tini as PID 1: docker stop's SIGTERM reaches robosync's handler, which writes its files.
    y << YAML::Key << "init" << YAML::Value << true;
    y << YAML::Key << "command" << YAML::Value << YAML::Flow << YAML::BeginSeq;
    if (h.robot.empty()) {
      y << "robosync-coordinator" << "--swarm" << swarm_file << "--out" << options.results_mount;
    } else {
      y << "robosync-agent" << "--swarm" << swarm_file << "--robot" << h.robot << "--out" << options.results_mount;
    }
    y << YAML::EndSeq;
    y << YAML::Key << "volumes" << YAML::Value << YAML::BeginSeq << (results.string() + ":" + options.results_mount) << YAML::EndSeq;
    y << YAML::Key << "networks" << YAML::Value << YAML::BeginMap << YAML::Key << "swarm" << YAML::Value << YAML::BeginMap
      << YAML::Key << "ipv4_address" << YAML::Value << h.address << YAML::EndMap << YAML::EndMap;
    y << YAML::Key << "labels" << YAML::Value << YAML::BeginMap << YAML::Key << "robosync.swarm" << YAML::Value << spec.name
      << YAML::Key << "robosync.role" << YAML::Value << (h.robot.empty() ? "coordinator" : "agent") << YAML::EndMap;
    y << YAML::EndMap;
  }
  y << YAML::EndMap;
  y << YAML::Key << "networks" << YAML::Value << YAML::BeginMap << YAML::Key << "swarm" << YAML::Value << YAML::BeginMap;
  y << YAML::Key << "name" << YAML::Value << plan.network;
  y << YAML::Key << "driver" << YAML::Value << "bridge";
  y << YAML::Key << "ipam" << YAML::Value << YAML::BeginMap << YAML::Key << "config" << YAML::Value << YAML::BeginSeq << YAML::BeginMap
    << YAML::Key << "subnet" << YAML::Value << plan.subnet << YAML::Key << "gateway" << YAML::Value << plan.gateway << YAML::EndMap
    << YAML::EndSeq << YAML::EndMap;
  y << YAML::EndMap << YAML::EndMap;
  y << YAML::EndMap;
  return "# Written by `robosync compose` for swarm '" + spec.name + "' (" + spec.source.string() + "): project " + plan.project +
         ", DDS domain " + std::to_string(plan.domain) + ".\n# docker-compose -p " + plan.project + " -f " +
         (results / "compose.yaml").string() + " up\n" + y.c_str() + "\n";
}

}  // namespace robosync::deploy
