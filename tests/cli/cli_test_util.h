// Running the orosim program from the CLI tests: exit status and combined output, and a
// fresh scratch directory per test.
#pragma once
#include <array>
#include <cstdio>
#include <filesystem>
#include <string>
#include <sys/wait.h>

namespace orosim::clitest {

struct Result {
  int code;
  std::string out;  // stdout and stderr
};

inline Result run(const std::string& args) {
  const std::string cmd = std::string(OROSIM_BINARY_DIR) + "/bin/orosim " + args + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  std::string out;
  std::array<char, 4096> buf;
  while (std::fgets(buf.data(), buf.size(), p)) out += buf.data();
  const int status = pclose(p);
  return {WEXITSTATUS(status), out};
}

// /tmp/orosim_cli_NAME, emptied; created when `create`.
inline std::filesystem::path scratchDir(const std::string& name, bool create) {
  auto d = std::filesystem::temp_directory_path() / ("orosim_cli_" + name);
  std::filesystem::remove_all(d);
  if (create) std::filesystem::create_directories(d);
  return d;
}

}  // namespace orosim::clitest
