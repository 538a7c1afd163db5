#include "polyshear/checks/paper_check.h"

#include <cmath>
#include <cstdio>

#include "polyshear/core/errors.h"

namespace polyshear::checks {

namespace {
std::string fmt(double x, const char* f = "%.4g") {
  char b[64];
  std::snprintf(b, sizeof b, f, x);
  return b;
}
std::string pm(const Constant& c) { return fmt(c.value) + " ± " + fmt(c.err, "%.2g"); }
const Constant* find(const std::vector<Constant>& cs, const std::string& name,
                     const std::string& group) {
  for (const auto& c : cs)
    if (c.name == name && c.group == group) return &c;
  return nullptr;
}
}  // namespace

std::vector<Constant> read_constants(const io::Table& t) {
  const auto cn = t.require_column("name"), cv = t.require_column("value"),
             ce = t.require_column("err"), cl = t.require_column("ci_low"),
             ch = t.require_column("ci_high"), cc = t.require_column("n"),
             cg = t.require_column("group");
  const int cf = t.find_column("fixed");  // (optional: files written before it have none)
  std::vector<Constant> out;
  for (std::size_t r = 0; r < t.rows.size(); ++r) {
    const std::string at = t.source + ":" + std::to_string(t.line_of_row[r]) + ": ";
    // A constant is a finite value with a finite error >= 0 and a finite interval ci_low <= ci_high:
    // anything else is not a result that a check could pass (a NaN value lies in no interval, yet
    // `ci_low <= paper <= ci_high` can hold for it).
    auto finite = [&](std::size_t col) {
      const double x = t.number(r, col);
      if (!std::isfinite(x))
        throw UsageError(at + "column '" + t.columns[col] + "' = " + t.rows[r][col] + " is not a finite number");
      return x;
    };
    Constant c;
    c.name = t.rows[r][cn];
    c.group = t.rows[r][cg];
    c.value = finite(cv);
    c.err = finite(ce);
    c.ci_low = finite(cl);
    c.ci_high = finite(ch);
    c.n = finite(cc);
    if (c.err < 0) throw UsageError(at + "column 'err' = " + t.rows[r][ce] + " is negative (a standard error is >= 0)");
    if (c.ci_low > c.ci_high)
      throw UsageError(at + "ci_low = " + t.rows[r][cl] + " is above ci_high = " + t.rows[r][ch] + " (an interval needs ci_low <= ci_high)");
    if (c.n < 0) throw UsageError(at + "column 'n' = " + t.rows[r][cc] + " is negative (a count is >= 0)");
    if (cf >= 0) {
      const std::string& f = t.rows[r][static_cast<std::size_t>(cf)];
      if (f != "0" && f != "1") throw UsageError(at + "column 'fixed' = " + f + " is not 0 or 1");
      c.fixed = f == "1" ? 1 : 0;
    }
    if (find(out, c.name, c.group))
      throw UsageError(at + "constant '" + c.name + "' of group '" + c.group + "' is listed twice (each name and group once)");
    out.push_back(c);
  }
  return out;
}

std::vector<Verdict> compare_with_paper(const io::Table& expected,
                                        const std::vector<Constant>& constants) {
  const auto cn = expected.require_column("name"), cg = expected.require_column("group"),
             cp = expected.require_column("paper"), ck = expected.require_column("kind"),
             cs = expected.require_column("source");
  std::vector<Verdict> out;
  for (std::size_t r = 0; r < expected.rows.size(); ++r) {
    const auto& row = expected.rows[r];
    Verdict v{row[cn], row[cg], row[ck], row[cs], row[cp], "missing", "not reproduced", false, true};
    const Constant* c = find(constants, v.name, v.group);
    if (c) {
      v.missing = false;
      v.reproduced = pm(*c);
      if (c->held_fixed()) {
        // A parameter held fixed in the fit (e.g. I_g0 = 4.5) is an input, not a result: it is
        // reported as such, never as an agreement.
        v.verdict = "fixed in the fit (an input, not tested)";
        v.ok = false;
      } else if (v.kind == "value") {
        const double p = expected.number(r, cp);
        v.ok = c->ci_low <= p && p <= c->ci_high;
        v.verdict = v.ok ? "agrees (within 95% CI)"
                         : "differs by " + fmt(std::fabs(c->value - p) / c->err, "%.1f") + " sigma";
      } else if (v.kind == "at_least") {
        const double p = expected.number(r, cp);
        v.ok = c->value >= p;
        v.verdict = v.ok ? "holds (>= " + v.paper + ")" : "fails (< " + v.paper + ")";
      } else if (v.kind == "less_than") {
        const Constant* o = find(constants, v.paper, v.group);
        if (!o) {
          v.missing = true;
          v.verdict = "not reproduced (" + v.paper + " missing)";
        } else {
          const double z = (o->value - c->value) / std::hypot(c->err, o->err);
          v.ok = c->value < o->value;
          v.paper += " = " + pm(*o);
          v.verdict = std::string(v.ok ? "holds" : "fails") + " (difference " + fmt(z, "%.1f") +
                      " sigma)";
        }
      } else {
        throw UsageError(expected.source + ":" + std::to_string(expected.line_of_row[r]) +
                         ": kind '" + v.kind + "' is not one of value, at_least, less_than");
      }
    }
    out.push_back(v);
  }
  return out;
}

std::vector<Verdict> compare_with_reference(const std::vector<Constant>& reference,
                                            const std::vector<Constant>& constants,
                                            double nsigma) {
  std::vector<Verdict> out;
  for (const auto& ref : reference) {
    Verdict v{ref.name, ref.group, "regression", "reference", pm(ref), "missing", "missing", false,
              true};
    if (const Constant* c = find(constants, ref.name, ref.group)) {
      v.missing = false;
      v.reproduced = pm(*c);
      const double s = std::hypot(c->err, ref.err);
      const double d = std::fabs(c->value - ref.value);
      v.ok = d <= nsigma * s || d == 0.0;
      v.verdict = (v.ok ? "same within " : "MOVED: ") + fmt(s > 0 ? d / s : 0.0, "%.1f") + " sigma";
    }
    out.push_back(v);
  }
  return out;
}

}  // namespace polyshear::checks
