#pragma once
/// Comparison of reproduced constants (fit-phic's constants.tsv) with the paper's
/// (paper_checks/expected.tsv) and with a stored reference of the same profile (regression).
#include <string>
#include <vector>

#include "polyshear/io/tsv.h"

namespace polyshear::checks {

/// One reproduced constant (a row of constants.tsv: name value err ci_low ci_high n group).
struct Constant {
  std::string name, group;
  double value = 0, err = 0, ci_low = 0, ci_high = 0, n = 0;
  /// Held fixed in the fit (an input echoed, e.g. I_g0 = 4.5): 1, or 0; -1 when the table has no
  /// `fixed` column (files written before it: then err = 0 with an empty interval means fixed).
  int fixed = -1;
  /// Held fixed in the fit, from the column or else from err = 0 and ci_low = ci_high.
  bool held_fixed() const { return fixed >= 0 ? fixed == 1 : err == 0.0 && ci_low == ci_high; }
};

/// Reads constants.tsv rows; throws UsageError (source:line, the column and the valid range) on a
/// missing column, a non-numeric or non-finite cell, err < 0, ci_low > ci_high, n < 0, a `fixed`
/// cell other than 0 or 1 (the column is optional), or a name and group listed twice.
std::vector<Constant> read_constants(const io::Table& t);

/// One line of the check table.
struct Verdict {
  std::string name, group, kind, source;
  std::string paper;       ///< the paper's value (or the other constant's name for less_than)
  std::string reproduced;  ///< "value ± err", or "missing"
  std::string verdict;     ///< "agrees (within 95% CI)", "differs by 2.3 sigma", ...
  bool ok = false;         ///< agrees / holds
  bool missing = false;
};

/// Compares each row of expected.tsv (columns `name group paper kind source`) with the
/// constants. Kinds: `value` — agrees when paper lies in [ci_low, ci_high], otherwise the distance
/// |value - paper|/err is reported in sigma; `at_least` — holds when value >= paper; `less_than`
/// — `paper` names another constant (same group) and it holds when value < that constant's value
/// (the distance is given in sigma of the difference). A constant held fixed in the fit
/// (Constant::held_fixed) is an input: its verdict says so and it does not count as agreeing.
std::vector<Verdict> compare_with_paper(const io::Table& expected,
                                        const std::vector<Constant>& constants);

/// Regression: each reference constant must be reproduced within `nsigma` combined standard
/// errors, sqrt(err^2 + err_ref^2) (two independent estimates of the same quantity). A constant
/// missing from the new set fails.
std::vector<Verdict> compare_with_reference(const std::vector<Constant>& reference,
                                            const std::vector<Constant>& constants,
                                            double nsigma);

}  // namespace polyshear::checks
