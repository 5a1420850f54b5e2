// robosync security init|renew SWARM.yaml --out DIR: the credentials of a secured swarm (docs/security.md).
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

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
  std::optional<std::string> valid_for;
  std::vector<std::string> robots;  // renew: only these participants
};

std::int64_t utc_option(const std::optional<std::string>& v, const char* name) {
  if (!v) return 0;
  const auto t = parse_utc(*v);
  if (!t) throw std::invalid_argument(fmt::format("security: {} '{}' is not YYYY-MM-DD or YYYY-MM-DDThh:mm:ss (UTC)", name, *v));
  return *t;
}

/// "90d", "12h", "30m", "45s" (or a plain number of seconds) as seconds.
std::int64_t duration_option(const std::string& v) {
  std::size_t used = 0;
  double n = 0.0;
  try {
    n = std::stod(v, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  const std::string unit = v.substr(used);
  const double scale = unit.empty() || unit == "s" ? 1.0 : unit == "m" ? 60.0 : unit == "h" ? 3600.0 : unit == "d" ? 86400.0 : 0.0;
  if (used == 0 || scale == 0.0 || !(n > 0.0)) {
    throw std::invalid_argument(fmt::format("security: --valid-for '{}' is not a duration such as 90d, 12h, 30m or 3600", v));
  }
  return static_cast<std::int64_t>(n * scale);
}

SecurityInitOptions options_of(const InitArgs& a) {
  SecurityInitOptions o;
  o.protection = a.protection == "all" ? SecurityProtection::All : SecurityProtection::Data;
  o.not_before = utc_option(a.not_before, "--not-before");
  o.not_after = utc_option(a.not_after, "--not-after");
  if (a.valid_for) {
    if (a.not_after) throw std::invalid_argument("security: --valid-for and --not-after say the same thing: give one");
    o.valid_for_s = duration_option(*a.valid_for);
  }
  return o;
}

void add_validity_options(CLI::App* cmd, InitArgs& a) {
  cmd->add_option("--not-before", a.not_before, "identities and permissions valid from (UTC; default: a minute ago)");
  cmd->add_option("--not-after", a.not_after, "identities and permissions valid until (UTC; default: --valid-for from now)");
  cmd->add_option("--valid-for", a.valid_for,
                  "identities and permissions valid for this long from now: 90d, 12h, 30m (default 365d; short-lived "
                  "identities renewed often are how a robot is cut off, docs/security.md)");
}

int init(const InitArgs& a) {
  const SwarmSpec spec = load_swarm_file(a.file);
  const SecurityInitOptions o = options_of(a);
  const std::filesystem::path dir = std::filesystem::absolute(a.out).lexically_normal();
  const auto r = security_init(spec, dir, o);
  spdlog::info("security init: {} CA in {}", r.new_ca ? "new" : "existing", security_ca_certificate(dir).parent_path().string());
  for (const auto& p : r.participants) spdlog::info("security init: {:>12}  {}", p, (dir / p).string());
  if (!spec.dds.secured()) {
    std::cout << fmt::format("{} is not secured yet: add to its dds section\n  security: {{dir: {}}}\n", a.file, dir.string());
  } else if (spec.dds.security_dir != dir) {
    std::cout << fmt::format("note: {} names dds.security.dir {}, not {}\n", a.file, spec.dds.security_dir.string(), dir.string());
  }
  std::cout << fmt::format("credentials of {} participants in {}, valid {} to {} UTC (keep {} off the robots)\n",
                           r.participants.size(), dir.string(), format_utc(r.not_before), format_utc(r.not_after),
                           security_ca_key(dir).string());
  return 0;
}

int renew(const InitArgs& a) {
  const SwarmSpec spec = load_swarm_file(a.file);
  const std::filesystem::path dir = std::filesystem::absolute(a.out).lexically_normal();
  const auto r = security_renew(spec, dir, a.robots, options_of(a));
  for (const auto& p : r.participants) spdlog::info("security renew: {:>12}  {}", p, (dir / p).string());
  std::cout << fmt::format(
      "renewed {} of {} participants in {}: valid {} to {} UTC; copy each renewed DIR/<participant>/ to its host "
      "and restart it there (a running participant keeps the identity it started with)\n",
      r.participants.size(), security_participants(spec).size(), dir.string(), format_utc(r.not_before),
      format_utc(r.not_after));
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
  add_validity_options(cmd, *a);
  cmd->callback([a, &result] { result.exit_code = init(*a); });

  auto r = std::make_shared<InitArgs>();
  auto* ren = group->add_subcommand(
      "renew", "re-issue identities and permissions with a new validity, signed by the CA already in DIR/ca (every "
               "participant, or those given with --robot); the others are left as they are");
  ren->add_option("swarm", r->file, "swarm YAML file")->required()->check(CLI::ExistingFile);
  ren->add_option("--out", r->out, "directory of the credentials (dds.security.dir), made by security init")->required()->check(CLI::ExistingDirectory);
  ren->add_option("--robot", r->robots, "renew only this participant (a robot id, coordinator or ros2); repeatable");
  add_validity_options(ren, *r);
  ren->callback([r, &result] { result.exit_code = renew(*r); });
}

}  // namespace robosync::cli::commands
