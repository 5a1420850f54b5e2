#pragma once

// The processes `robosync launch` runs: agents, the coordinator, Fast DDS discovery servers.

#include <sys/types.h>

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace robosync::cli::commands {

/// fork + exec of `exe` (a path, or a name looked up on PATH) with the child in its own process
/// group (Ctrl-C reaches only `launch`, which forwards it) and a parent-death signal (a killed
/// `launch` leaves no orphans). stdout and stderr go to `log` when given. Throws when fork fails;
/// a failed exec shows as exit status 127.
pid_t spawn(const std::filesystem::path& exe, const std::vector<std::string>& args,
            const std::optional<std::filesystem::path>& log);

/// "exited with status N" / "was killed by signal N (name)".
std::string describe_exit(int status);

/// The first executable called `name` on PATH; nullopt when there is none.
std::optional<std::filesystem::path> find_on_path(const std::string& name);

}  // namespace robosync::cli::commands
