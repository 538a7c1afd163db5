#pragma once
/// Tab-separated tables, the lingua franca between polyshear tools (docs/ARCHITECTURE.md):
/// `# key: value` provenance lines, one header row of column names, then tab-separated rows,
/// numbers printed as %.10g.
#include <cstddef>
#include <iosfwd>
#include <string>
#include <utility>
#include <vector>

namespace polyshear::io {

/// A number as every polyshear table prints it (%.10g; "nan", "inf", "-inf" for non-finite).
std::string format_number(double x);

/// Shell-style quoting of a command line, for provenance lines.
std::string quote_command_line(int argc, const char* const* argv);

/// Provenance written at the top of every table: tool, version, command line, then extras
/// (e.g. seed) in the order given.
struct Provenance {
  std::string tool;
  std::string command_line;
  std::vector<std::pair<std::string, std::string>> extra;
};

/// Writes the `# key: value` lines of `p` (tool, version, command, extras).
void write_provenance(std::ostream& os, const Provenance& p);
/// Writes one tab-separated row followed by a newline.
void write_row(std::ostream& os, const std::vector<std::string>& fields);
/// Writes one row of numbers formatted with format_number.
void write_number_row(std::ostream& os, const std::vector<double>& values);

/// A table read from a TSV file. Cells are kept as text; numeric access reports the
/// source, line and column of any cell that is not a number.
struct Table {
  std::string source;                                      ///< file name, or "stdin"
  std::vector<std::pair<std::string, std::string>> meta;   ///< provenance lines before the header
  std::vector<std::pair<std::string, std::string>> trailer;  ///< `# key: value` lines after it
  std::vector<std::string> columns;                        ///< header
  std::vector<std::vector<std::string>> rows;              ///< cells, one vector per data row
  std::vector<std::size_t> line_of_row;                    ///< 1-based line number of each row

  /// Index of a column, or -1 when absent.
  int find_column(const std::string& name) const;
  /// Index of a column; throws UsageError naming the source and the available columns.
  std::size_t require_column(const std::string& name) const;
  /// The cell at (row, col) as a number; throws UsageError with source:line and column name.
  double number(std::size_t row, std::size_t col) const;
  /// A whole numeric column (require_column + number for every row).
  std::vector<double> numeric_column(const std::string& name) const;
  /// Value of a provenance key, or empty when absent.
  std::string meta_value(const std::string& key) const;
};

/// Reads a table from a stream. Blank lines and `#` lines after the header are skipped; a row
/// whose field count differs from the header's is a UsageError naming the line.
Table read_tsv(std::istream& in, const std::string& source);
/// Reads a table from a file, or from stdin when `path` is "-".
Table read_tsv_file(const std::string& path);

/// Parses a whole string as a double (leading/trailing blanks allowed); false if it is not one.
bool parse_double(const std::string& s, double& out);

}  // namespace polyshear::io
