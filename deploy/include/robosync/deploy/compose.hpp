#pragma once

// `robosync compose`: a swarm as docker-compose services, every process its own host. The
// coordinator and one container per robot on a bridge network of their own with fixed addresses;
// DDS over UDP only (shared memory does not cross containers) with unicast discovery of those
// addresses; the results folder mounted into every container (docs/docker.md).

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "robosync/swarm/swarm_spec.hpp"

namespace robosync::deploy {

struct ComposeOptions {
  std::string subnet = "10.213.0.0/24";  ///< the swarm network's IPv4 subnet (a.b.c.d/n, n in 8..29)
  std::string image = "robosync:latest";
  std::string project;                   ///< compose project name; empty: from the swarm name
  std::optional<int> domain;             ///< overrides the swarm file's dds.domain
  std::string user;                      ///< "uid:gid" the processes run as; empty: the image's user
  std::string results_mount = "/results";  ///< where the results folder appears in the containers
  /// Non-empty: container k (0 the coordinator, then the robots) runs under the cgroup
  /// <prefix><k>, one per host index and top-level, so that under CPU contention each container
  /// weighs as much as one host process. Without it, the engine's cgroupfs driver puts every
  /// container under /docker, whose single weight all of them share (docs/docker.md, "Rate").
  std::string cgroup_parent_prefix;
  /// Participant indices probed at each peer address: one process per container, whose agent may
  /// open a second participant (the ROS 2 mirror); a third is slack.
  int max_participant_index = 2;
};

/// One container: the coordinator (robot empty) or one robot's agent.
struct ComposeHost {
  std::string service;    ///< compose service and host name: "coordinator" or the robot id
  std::string container;  ///< <project>-<service>: what `docker kill`, `docker start` take
  std::string address;    ///< fixed IPv4 address on the swarm network
  std::string robot;
};

struct ComposePlan {
  std::string project;
  std::string network;  ///< the docker network's name (<project>-net)
  std::string subnet;   ///< normalized: the network address / prefix
  std::string gateway;
  int domain = 0;
  std::vector<ComposeHost> hosts;  ///< coordinator first, then the robots in file order
  [[nodiscard]] const ComposeHost& host(const std::string& service) const;
};

/// Addresses and names. Throws std::invalid_argument (with the reason) for a malformed subnet, a
/// subnet too small for the swarm, or a robot called "coordinator".
[[nodiscard]] ComposePlan plan_compose(const swarm::SwarmSpec& spec, const ComposeOptions& options);

/// The swarm file as the containers read it: `source`'s text with its dds section set to UDP on
/// the containers' interfaces (loopback_only false) and unicast discovery of every host in the
/// plan (mode peers), on the plan's domain. Everything else is kept.
[[nodiscard]] std::string container_swarm_yaml(const std::filesystem::path& source, const ComposePlan& plan,
                                               const ComposeOptions& options);

/// The docker-compose file (format 2.4: docker-compose 1.29 and `docker compose` read it) that runs
/// the plan with `results` (an absolute host path) mounted at options.results_mount, where the
/// containers also find swarm.yaml.
[[nodiscard]] std::string compose_yaml(const swarm::SwarmSpec& spec, const ComposePlan& plan, const ComposeOptions& options,
                                       const std::filesystem::path& results);

/// A docker-compose project name from a swarm name: lower case, [a-z0-9_-], starting with a letter
/// or digit.
[[nodiscard]] std::string compose_project_name(const std::string& swarm_name);

/// What `robosync compose` is asked for.
struct ComposeRunOptions {
  std::string file;  ///< the swarm file
  std::string out;   ///< where compose.yaml, swarm.yaml and the results go
  ComposeOptions options;
  /// PREFIX, "none" or "auto" (cgroupfs driver: /robosync-host<k>; docs/docker.md).
  std::string cgroup_parent = "auto";
  bool run = false;       ///< also bring the swarm up, wait for its end, take it down, summarize
  bool no_plots = false;
  double timeout_s = 0.0;  ///< with run: stop after this long; 0: ready timeout + duration + 60 s
};

struct ComposeResult {
  int exit_code = 0;  ///< 0, 1 (a container failed or the run timed out), 130 (interrupted)
  ComposePlan plan;
  std::filesystem::path out;  ///< absolute
};

/// Writes DIR/compose.yaml and DIR/swarm.yaml (and the credentials of a secured swarm); with
/// `run`, runs the swarm with docker-compose and writes the run summary. Throws
/// std::runtime_error when docker or docker-compose is missing or `up` fails.
ComposeResult compose(const ComposeRunOptions& options);

}  // namespace robosync::deploy
