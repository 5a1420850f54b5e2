// robosync security init SWARM.yaml --out DIR: the credentials of a secured swarm (docs/security.md).
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <iostream>
#include <memory>
#include <optional>
#include <string>

#include "commands.hpp"
#include "robosync/deploy/security_init.hpp"
#include "robosync/swarm/swarm_spec.hpp"

namespace robosync::cli::commands {

using namespace swarm;
using namespace deploy;

namespace {

struct InitArgs {
  std::string file;
  std::string out;
  std::string protection = "data";
  std::optional<std::string> not_before;
  std::optional<std::string> not_after;
};

std::int64_t utc_option(const std::optional<std::string>& v, const char* name) {
  if (!v) return 0;
  const auto t = parse_utc(*v);
  if (!t) throw std::invalid_argument(fmt::format("security init: {} '{}' is not YYYY-MM-DD or YYYY-MM-DDThh:mm:ss (UTC)", name, *v));
  return *t;
}

int init(const InitArgs& a) {
  const SwarmSpec spec = load_swarm_file(a.file);
  SecurityInitOptions o;
  o.protection = a.protection == "all" ? SecurityProtection::All : SecurityProtection::Data;
  o.not_before = utc_option(a.not_before, "--not-before");
  o.not_after = utc_option(a.not_after, "--not-after");
  const std::filesystem::path dir = std::filesystem::absolute(a.out).lexically_normal();
  const auto r = security_init(spec, dir, o);
  spdlog::info("security init: {} CA in {}", r.new_ca ? "new" : "existing", security_ca_certificate(dir).parent_path().string());
  for (const auto& p : r.participants) spdlog::info("security init: {:>12}  {}", p, (dir / p).string());
  if (!spec.dds.secured()) {
    std::cout << fmt::format("{} is not secured yet: add to its dds section\n  security: {{dir: {}}}\n", a.file, dir.string());
  } else if (spec.dds.security_dir != dir) {
    std::cout << fmt::format("note: {} names dds.security.dir {}, not {}\n", a.file, spec.dds.security_dir.string(), dir.string());
  }
  std::cout << fmt::format("credentials of {} participants in {} (keep {} off the robots)\n", r.participants.size(),
                           dir.string(), security_ca_key(dir).string());
  return 0;
}

}  // namespace

void add_security(CLI::App& app, Result& result) {
  auto* group = app.add_subcommand("security", "DDS Security credentials of a swarm (docs/security.md)");
  group->require_subcommand(1);
  auto a = std::make_shared<InitArgs>();
  auto* cmd = group->add_subcommand(
      "init", "create a CA (or reuse DIR/ca), one identity per agent, the coordinator and ros2, and the signed "
              "governance and permissions documents");
  cmd->add_option("swarm", a->file, "swarm YAML file")->required()->check(CLI::ExistingFile);
  cmd->add_option("--out", a->out, "directory of the credentials (dds.security.dir)")->required();
  cmd->add_option("--protection", a->protection,
                  "data: payloads, discovery and liveliness encrypted; all: every submessage encrypted and every "
                  "RTPS message signed too")
      ->check(CLI::IsMember({"data", "all"}))
      ->capture_default_str();
  cmd->add_option("--not-before", a->not_before, "identities and permissions valid from (UTC; default: now)");
  cmd->add_option("--not-after", a->not_after, "identities and permissions valid until (UTC; default: in 365 days)");
  cmd->callback([a, &result] { result.exit_code = init(*a); });
}

}  // namespace robosync::cli::commands
