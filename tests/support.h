#pragma once
// Helpers for the CLI tests: run a tool through the shell, capture stdout, stderr, exit status.
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

namespace polyshear::test {

struct CmdResult {
  int status = -1;  ///< exit status (or 128 + signal)
  std::string out, err;
};

/// Path of a built tool, e.g. tool("gsd-gen").
inline std::string tool(const std::string& name) { return std::string(POLYSHEAR_BIN_DIR) + "/" + name; }
/// Path inside the source tree.
inline std::string source_path(const std::string& rel) {
  return std::string(POLYSHEAR_SOURCE_DIR) + "/" + rel;
}

inline std::string slurp(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

/// Writes `text` to `path` (replacing it).
inline void write_text(const std::string& path, const std::string& text) {
  std::ofstream f(path, std::ios::binary);
  f << text;
}

/// A fresh temporary directory, removed when the object goes out of scope.
struct TempDir {
  std::string path;
  TempDir() {
    char tmpl[] = "/tmp/polyshear-test-XXXXXX";
    const char* p = mkdtemp(tmpl);
    path = p ? p : "/tmp";
  }
  ~TempDir() {
    if (path.rfind("/tmp/polyshear-test-", 0) == 0) {
      const std::string cmd = "rm -rf '" + path + "'";
      [[maybe_unused]] int rc = std::system(cmd.c_str());
    }
  }
  std::string file(const std::string& name) const { return path + "/" + name; }
};

/// Runs `cmd` with /bin/sh; stdout and stderr are captured through temporary files.
inline CmdResult run(const std::string& cmd) {
  TempDir t;
  const std::string o = t.file("out"), e = t.file("err");
  const std::string full = "( " + cmd + " ) >'" + o + "' 2>'" + e + "' </dev/null";
  const int raw = std::system(full.c_str());
  CmdResult r;
  if (WIFEXITED(raw)) r.status = WEXITSTATUS(raw);
  else if (WIFSIGNALED(raw)) r.status = 128 + WTERMSIG(raw);
  r.out = slurp(o);
  r.err = slurp(e);
  return r;
}

}  // namespace polyshear::test
