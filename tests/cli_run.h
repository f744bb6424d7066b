// cli_run.h — running the built `flowstep` binary as a user would, for the CLI tests.
#pragma once
#include "tests/test_data.h"

#include <sys/wait.h>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace testcli {

struct Run {
  int status = -1;
  std::string out, err;
};

inline std::string slurp(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// `flowstep ARGS`, its stdout and stderr captured.
inline Run flowstep(const std::string& args) {
  const std::filesystem::path dir = testdata::temp_dir();
  const std::string out = (dir / "cli.out").string(), err = (dir / "cli.err").string();
  Run run;
  const int raw = std::system((std::string("\"") + FLOWSTEP_EXE + "\" " + args + " >" + out + " 2>" + err).c_str());
  run.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  run.out = slurp(out);
  run.err = slurp(err);
  return run;
}

// A failed run that said why on exactly one line.
inline bool one_line_error(const Run& r) {
  return r.status != 0 && r.err.find("error") != std::string::npos && r.err.find('\n') == r.err.size() - 1;
}

}  // namespace testcli
