// Runs the built viaface binary (VIAFACE_BINARY) as a user would and captures what it prints.
#pragma once

#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <string>

namespace viaface::testing {

struct RunResult {
  int exit_code = -1;
  std::string output;  // stdout and stderr together
};

/// A shell command's exit code and its stdout and stderr together.
inline RunResult RunShell(const std::string& command) {
  RunResult result;
  FILE* pipe = ::popen((command + " 2>&1").c_str(), "r");
  char buffer[4096];
  while (std::size_t n = std::fread(buffer, 1, sizeof buffer, pipe)) result.output.append(buffer, n);
  const int status = ::pclose(pipe);
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return result;
}

/// `viaface --quiet ARGS`, through the shell.
inline RunResult RunViaface(const std::string& args) {
  return RunShell(std::string(VIAFACE_BINARY) + " --quiet " + args);
}

/// A path quoted for the shell (test paths hold no single quotes).
inline std::string Quote(const std::filesystem::path& p) { return "'" + p.native() + "'"; }

}  // namespace viaface::testing
