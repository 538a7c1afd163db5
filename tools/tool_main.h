#pragma once
/// The shared skeleton of every polyshear main: parse with CLI11, run the library call, map
/// errors onto the documented exit codes (0 ok, 1 runtime failure, 2 bad usage or input) and print
/// them as `TOOL: error: ...` on stderr.
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdlib>
#include <exception>
#include <iostream>
#include <string>

#include "polyshear/core/errors.h"
#include "polyshear/core/version.h"

namespace polyshear::tools {

/// Adds `--version` to `app`.
inline void add_version_flag(CLI::App& app) {
  app.set_version_flag("--version", app.get_name() + " " + std::string(polyshear::version_string));
}

/// Parses argv into `app`, then runs `body()` (which returns an exit code).
template <class Body>
int run_tool(CLI::App& app, int argc, char** argv, Body&& body) {
  const std::string tool = app.get_name();
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << tool << ": error: " << e.what() << "\n"
              << "Run '" << tool << " --help' for the list of options.\n";
    return kExitUsage;
  }
  // NaN is never a valid value: several options use it as "not given" (their defaults are
  // derived from the grains), and every range test `x < lo || x > hi` lets it through.
  for (const CLI::Option* o : app.get_options()) {
    if (o->get_type_name() != "FLOAT") continue;
    for (const std::string& r : o->results()) {
      char* end = nullptr;
      const double v = std::strtod(r.c_str(), &end);
      if (end != r.c_str() && std::isnan(v)) {
        std::cerr << tool << ": error: " << o->get_name() << ": got '" << r << "', not a number\n";
        return kExitUsage;
      }
    }
  }
  try {
    return body();
  } catch (const UsageError& e) {
    std::cerr << tool << ": error: " << e.what() << "\n";
    return kExitUsage;
  } catch (const RuntimeFailure& e) {
    std::cerr << tool << ": error: " << e.what() << "\n";
    return kExitRuntime;
  } catch (const std::exception& e) {
    std::cerr << tool << ": error: " << e.what() << "\n";
    return kExitRuntime;
  }
}

}  // namespace polyshear::tools
