#pragma once

// The property the DDS Security files fuzzer checks, shared with its regression test
// (tests/unit/deploy/fuzz_regression_test.cpp), which replays tests/fuzz/regressions/security_files/.
//
// robosync reads a participant's six credential files itself, before a vendor does
// (transport::check_security): PEM certificates and key, S/MIME-signed governance and
// permissions, and the permissions' validity. A robot's files arrive from wherever the user
// copied them; any of them may be cut short, edited or not what its name says. The first byte
// picks a file of a genuine credential set (made once by the real `security init`) and how the
// rest of the bytes replace it (whole, or spliced into the genuine file at an offset). Whatever
// the file holds, the check passes or refuses with std::runtime_error; nothing else escapes. The
// bytes are also read as a permissions document whose validity is parsed: an end date found
// prints and parses back to itself.

#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

#include "fuzz_bytes.hpp"
#include "robosync/deploy/security_init.hpp"
#include "robosync/swarm/swarm_spec.hpp"

namespace robosync::fuzz {

/// A genuine credential set in a scratch directory of this process, made on first use.
struct GenuineCredentials {
  GenuineCredentials() {
    dir = std::filesystem::temp_directory_path() / ("robosync-fuzz-security-" + std::to_string(::getpid()));
    std::filesystem::remove_all(dir);
    const auto spec = swarm::load_swarm_text(R"(name: fuzz
control_period: 0.002
duration: 1.0
defaults:
  plant: {type: planar, plane: horizontal, links: [{length: 0.5, mass: 2.0}]}
  initial: {q: [0.0]}
  controller: {type: pdplus, kp: [100], kd: 20}
robots:
  - id: arm1
  - id: arm2
coupling: {topology: all-to-all, gain: 1.0}
trajectory: {type: sinusoid, amplitude: [0.5], frequency: 0.25}
)",
                                             "fuzz.yaml");
    (void)deploy::security_init(spec, dir, {});
    files = swarm::security_files(dir, "arm1");
    paths = {files.identity_ca, files.certificate, files.private_key, files.permissions_ca, files.governance, files.permissions};
    for (const auto& p : paths) {
      std::ifstream in(p, std::ios::binary);
      std::stringstream ss;
      ss << in.rdbuf();
      contents.push_back(ss.str());
    }
  }
  ~GenuineCredentials() {
    std::error_code ec;
    std::filesystem::remove_all(dir, ec);
  }
  std::filesystem::path dir;
  transport::DdsSecurity files;
  std::vector<std::string> paths, contents;
};

inline void check_security_files(const std::uint8_t* data, std::size_t size) {
  static const GenuineCredentials genuine;
  Bytes in(data, size);
  const std::uint8_t how = in.u8();
  const std::size_t which = how % 6;
  const bool splice = (how / 6) % 2 == 1;
  std::string text;
  if (splice) {
    text = genuine.contents[which];
    const std::size_t at = in.raw<std::uint16_t>() % (text.size() + 1);
    const std::string patch = in.rest();
    text.replace(at, std::min(patch.size(), text.size() - at), patch);
  } else {
    text = in.rest();
  }

  {
    // The text as a permissions document: an end date read from it is a real date.
    const auto end = transport::permissions_not_after(text, "CN=arm1,OU=fuzz,O=robosync");
    if (end && transport::parse_utc(transport::format_utc(*end)) != end) sample_property_broken("a not_after that does not round-trip");
  }

  const std::filesystem::path fuzzed = genuine.dir / ("fuzzed-" + std::to_string(which));
  {
    std::ofstream out(fuzzed, std::ios::binary | std::ios::trunc);
    out << text;
  }
  transport::DdsSecurity s = genuine.files;
  std::string* const slot[] = {&s.identity_ca, &s.certificate, &s.private_key, &s.permissions_ca, &s.governance, &s.permissions};
  *slot[which] = fuzzed.string();
  try {
    transport::check_security(s);
  } catch (const std::runtime_error&) {
    // refused, with the file's name and the reason
  }
}

}  // namespace robosync::fuzz
