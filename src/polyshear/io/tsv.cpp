#include "polyshear/io/tsv.h"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <sstream>

#include "polyshear/core/errors.h"
#include "polyshear/core/version.h"

namespace polyshear::io {

std::string format_number(double x) {
  if (std::isnan(x)) return "nan";
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.10g", x);
  return buf;
}

std::string quote_command_line(int argc, const char* const* argv) {
  std::string out;
  for (int i = 0; i < argc; ++i) {
    const std::string a = argv[i];
    if (i) out += ' ';
    const bool plain = !a.empty() && a.find_first_not_of(
                                         "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                                         "0123456789-_./=:,+@%") == std::string::npos;
    if (plain) {
      out += a;
    } else {
      out += '\'';
      for (char c : a) out += (c == '\'') ? std::string("'\\''") : std::string(1, c);
      out += '\'';
    }
  }
  return out;
}

void write_provenance(std::ostream& os, const Provenance& p) {
  os << "# tool: " << p.tool << '\n';
  os << "# version: " << version_string << '\n';
  os << "# command: " << p.command_line << '\n';
  for (const auto& [k, v] : p.extra) os << "# " << k << ": " << v << '\n';
}

void write_row(std::ostream& os, const std::vector<std::string>& fields) {
  for (std::size_t i = 0; i < fields.size(); ++i) {
    if (i) os << '\t';
    os << fields[i];
  }
  os << '\n';
}

void write_number_row(std::ostream& os, const std::vector<double>& values) {
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (i) os << '\t';
    os << format_number(values[i]);
  }
  os << '\n';
}

bool parse_double(const std::string& s, double& out) {
  const char* b = s.c_str();
  while (*b == ' ') ++b;
  if (*b == '\0') return false;
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(b, &end);
  if (end == b) return false;
  while (*end == ' ' || *end == '\r') ++end;
  if (*end != '\0') return false;
  out = v;
  return true;
}

namespace {
std::vector<std::string> split_tabs(const std::string& line) {
  std::vector<std::string> f;
  std::size_t start = 0;
  for (;;) {
    const std::size_t t = line.find('\t', start);
    f.push_back(line.substr(start, t == std::string::npos ? std::string::npos : t - start));
    if (t == std::string::npos) break;
    start = t + 1;
  }
  if (!f.empty() && !f.back().empty() && f.back().back() == '\r') f.back().pop_back();
  return f;
}
}  // namespace

Table read_tsv(std::istream& in, const std::string& source) {
  Table t;
  t.source = source;
  std::string line;
  std::size_t lineno = 0;
  bool have_header = false;
  while (std::getline(in, line)) {
    ++lineno;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.find_first_not_of(" \t") == std::string::npos) continue;
    if (line[0] == '#') {
      std::string body = line.substr(1);
      const auto colon = body.find(':');
      auto trim = [](std::string s) {
        const auto a = s.find_first_not_of(' ');
        const auto b = s.find_last_not_of(' ');
        return a == std::string::npos ? std::string() : s.substr(a, b - a + 1);
      };
      if (colon != std::string::npos)
        (have_header ? t.trailer : t.meta).emplace_back(trim(body.substr(0, colon)), trim(body.substr(colon + 1)));
      continue;
    }
    auto fields = split_tabs(line);
    if (!have_header) {
      t.columns = std::move(fields);
      have_header = true;
      continue;
    }
    if (fields.size() != t.columns.size()) {
      throw UsageError(source + ":" + std::to_string(lineno) + ": expected " +
                       std::to_string(t.columns.size()) + " tab-separated fields (as the header), got " +
                       std::to_string(fields.size()));
    }
    t.rows.push_back(std::move(fields));
    t.line_of_row.push_back(lineno);
  }
  if (in.bad()) throw RuntimeFailure(source + ": read error");
  if (!have_header) throw UsageError(source + ": no header row (empty table)");
  return t;
}

Table read_tsv_file(const std::string& path) {
  if (path == "-") return read_tsv(std::cin, "stdin");
  std::ifstream f(path);
  if (!f) throw UsageError(path + ": cannot open for reading");
  return read_tsv(f, path);
}

int Table::find_column(const std::string& name) const {
  for (std::size_t i = 0; i < columns.size(); ++i)
    if (columns[i] == name) return static_cast<int>(i);
  return -1;
}

std::size_t Table::require_column(const std::string& name) const {
  const int i = find_column(name);
  if (i < 0) {
    std::string have;
    for (const auto& c : columns) have += (have.empty() ? "" : " ") + c;
    throw UsageError(source + ": missing column '" + name + "' (columns: " + have + ")");
  }
  return static_cast<std::size_t>(i);
}

double Table::number(std::size_t row, std::size_t col) const {
  double v = 0;
  if (!parse_double(rows.at(row).at(col), v)) {
    throw UsageError(source + ":" + std::to_string(line_of_row.at(row)) + ": column '" +
                     columns.at(col) + "': not a number: '" + rows[row][col] + "'");
  }
  return v;
}

std::vector<double> Table::numeric_column(const std::string& name) const {
  const std::size_t c = require_column(name);
  std::vector<double> v(rows.size());
  for (std::size_t r = 0; r < rows.size(); ++r) v[r] = number(r, c);
  return v;
}

std::string Table::meta_value(const std::string& key) const {
  for (const auto& [k, v] : meta)
    if (k == key) return v;
  return {};
}

}  // namespace polyshear::io
