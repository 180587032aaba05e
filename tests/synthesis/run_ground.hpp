#pragma once
// Runs ama-ground as a user does and collects its exit status and output.
#include <sys/wait.h>

#include <cstdio>
#include <string>

namespace ama::test {

struct Run {
  int status = -1;
  std::string out;
};

/// `ama-ground ARGS`; `redirect` is appended to the shell command (e.g. "2>/dev/null" or "2>&1"),
/// `environment` ("NAME=VALUE ") put before it.
inline Run run_ground(const std::string& args, const std::string& redirect, const std::string& environment = "") {
  const std::string cmd = environment + std::string(AMA_BINARY_DIR) + "/bin/ama-ground " + args + " " + redirect;
  Run r;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return r;
  char buf[4096];
  std::size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) r.out.append(buf, n);
  const int st = pclose(p);
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

}  // namespace ama::test
