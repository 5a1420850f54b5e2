#pragma once

// Child processes of the supervising commands (`launch`, `latency`, `scale`).

#include <sys/types.h>

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace robosync::deploy {

/// fork + exec with the child in its own process group (Ctrl-C reaches only the parent, which
/// forwards it) and a parent-death signal (a killed parent leaves no orphans). stdout and stderr
/// go to `log` when given. Throws std::runtime_error when fork fails.
pid_t spawn(const std::filesystem::path& exe, const std::vector<std::string>& args,
            const std::optional<std::filesystem::path>& log);

/// spawn() and wait for the child; a stop request (SIGINT/SIGTERM, g_stop_requested) is passed
/// on to it as SIGINT so it writes its files on the way out. Returns the waitpid status.
int spawn_and_wait(const std::filesystem::path& exe, const std::vector<std::string>& args,
                   const std::optional<std::filesystem::path>& log);

/// "exited with status N" / "was killed by signal N (name)".
[[nodiscard]] std::string describe_exit(int status);

/// The first executable called `name` on PATH; nullopt when there is none.
[[nodiscard]] std::optional<std::filesystem::path> find_on_path(const std::string& name);

/// This executable (/proc/self/exe).
[[nodiscard]] std::filesystem::path own_exe();

}  // namespace robosync::deploy
