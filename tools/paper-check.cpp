// paper-check: compare fit-phic's constants.tsv with the paper's constants
// (paper_checks/expected.tsv) and, optionally, with a stored reference of the same profile.
#include <filesystem>
#include <iostream>

#include "polyshear/checks/paper_check.h"
#include "polyshear/io/atomic_file.h"
#include "polyshear/io/tsv.h"
#include "tool_main.h"

using namespace polyshear;

int main(int argc, char** argv) {
  CLI::App app{
      "Compare reproduced constants (constants.tsv from fit-phic) with the paper's.\n"
      "Prints one line per constant: name, group, paper, reproduced ± err, verdict. A value agrees\n"
      "when the paper's number lies in the reproduced 95% interval; otherwise the distance is\n"
      "given in standard errors. With --reference, every stored constant of the profile must be\n"
      "reproduced within --nsigma combined errors (regression check; exit 1 if one moved).\n"
      "Exit status: 0 ok, 1 a constant moved (with --reference) or an I/O error, 2 bad usage or bad\n"
      "input (a missing column, a non-finite value, err < 0, ci_low > ci_high, a constant twice).",
      "paper-check"};
  app.footer("Examples:\n  paper-check build/quick/constants_all.tsv --markdown\n"
             "  paper-check build/quick/constants_all.tsv --reference paper_checks/reference/quick.tsv\n");
  tools::add_version_flag(app);
  static const std::string kDefaultExpected = "paper_checks/expected.tsv";
  std::string constants_path, expected_path = kDefaultExpected, reference_path, out = "-";
  double nsigma = 3.0;
  bool markdown = false;
  app.add_option("constants", constants_path, "constants.tsv from fit-phic ('-' = stdin)")->required();
  app.add_option("--expected", expected_path,
                 "the paper's constants (the default is looked up in the current directory, then in\n"
                 "the source tree the tool was built in: <bin>/../../paper_checks/expected.tsv)")
      ->capture_default_str();
  app.add_option("--reference", reference_path, "stored constants of this profile (regression)");
  app.add_option("--nsigma", nsigma, "regression tolerance in combined standard errors, in (0, 100]")
      ->capture_default_str();
  app.add_flag("--markdown", markdown, "print a Markdown table instead of TSV");
  app.add_option("-o,--output", out, "output file (default stdout)");
  return tools::run_tool(app, argc, argv, [&] {
    if (!(nsigma > 0 && nsigma <= 100))
      throw UsageError("--nsigma = " + io::format_number(nsigma) + " is outside the valid range (0, 100]");
    // The default --expected from any directory: the source tree's copy when the current
    // directory has none (the tools live in <source>/<build>/bin).
    if (expected_path == kDefaultExpected && !std::filesystem::exists(expected_path)) {
      std::error_code ec;
      const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
      const auto tree = exe.parent_path().parent_path().parent_path() / kDefaultExpected;
      if (!ec && std::filesystem::exists(tree)) expected_path = tree.string();
    }
    const auto constants = checks::read_constants(io::read_tsv_file(constants_path));
    auto verdicts = checks::compare_with_paper(io::read_tsv_file(expected_path), constants);
    std::size_t moved = 0;
    if (!reference_path.empty()) {
      const auto reg = checks::compare_with_reference(
          checks::read_constants(io::read_tsv_file(reference_path)), constants, nsigma);
      for (const auto& v : reg) moved += v.ok ? 0 : 1;
      verdicts.insert(verdicts.end(), reg.begin(), reg.end());
    }
    io::Output output(out);
    std::ostream& os = output.stream();
    if (markdown) {
      os << "| constant | group | paper | reproduced | verdict |\n|---|---|---|---|---|\n";
      for (const auto& v : verdicts)
        os << "| " << v.name << " | " << v.group << " | " << v.paper << " | " << v.reproduced
           << " | " << v.verdict << " |\n";
    } else {
      io::write_provenance(os, {"paper-check", io::quote_command_line(argc, argv), {}});
      io::write_row(os, {"name", "group", "kind", "paper", "reproduced", "verdict", "ok", "source"});
      for (const auto& v : verdicts)
        io::write_row(os, {v.name, v.group, v.kind, v.paper, v.reproduced, v.verdict,
                           v.ok ? "1" : "0", v.source});
    }
    output.commit();
    if (moved) {
      std::cerr << "paper-check: error: " << moved << " constant(s) moved beyond " << nsigma
                << " sigma from the reference " << reference_path << "\n";
      return kExitRuntime;
    }
    return kExitOk;
  });
}
