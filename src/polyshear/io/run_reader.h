#pragma once
/// Reading a run for analysis: the root attributes (run parameters, GSD statistics) and the scalar
/// time series, either from a run.h5 (DESIGN.md / COMMON.md contract, HDF5 1.10 C API) or from the
/// series TSV that `shear-sim --tsv` prints (provenance `# key: value` lines with the same names as
/// the attributes, a header row of series names, one row per output time).
#include <cstddef>
#include <iosfwd>
#include <map>
#include <string>
#include <vector>

namespace polyshear::io {

/// String root attributes of the run.h5 contract.
const std::vector<std::string>& run_string_attributes();
/// Numeric root attributes of the run.h5 contract (scalar float64; NaN when not applicable).
const std::vector<std::string>& run_number_attributes();
/// Scalar series every run.h5 holds, in the contract's order (time strain height phi_s ...).
const std::vector<std::string>& run_series_names();

/// A run as read from run.h5 or a series TSV.
struct RunSeries {
  std::string source;                      ///< file name, or "stdin"
  std::map<std::string, std::string> strings;  ///< string attributes (and non-numeric TSV provenance)
  std::map<std::string, double> numbers;       ///< numeric attributes
  std::vector<std::string> names;          ///< scalar series in file order, time and strain included
  std::vector<std::vector<double>> values; ///< one vector per name, all of the same length
  std::vector<std::size_t> line_of_sample; ///< TSV: 1-based line of each sample; empty for HDF5

  /// The series called `name`, or nullptr.
  const std::vector<double>* find(const std::string& name) const;
  /// A numeric attribute, NaN when absent.
  double number(const std::string& key) const;
  /// A string attribute, empty when absent.
  std::string string(const std::string& key) const;
  /// Number of samples (length of the time series).
  std::size_t size() const { return values.empty() ? 0 : values.front().size(); }
};

/// True when the file starts with the HDF5 signature (at offset 0 or a power-of-two user block).
bool is_hdf5_file(const std::string& path);

/// Series in which a NaN is an error. NaN elsewhere is a value that is undefined at that output
/// time (e.g. Z_c2 when no grain has two contacts in a dilute flow) and is passed on; +-inf is
/// always an error. An empty set means every series is strict.
using StrictSeries = std::vector<std::string>;

/// Reads a run.h5. Root attributes: strings (variable- or fixed-length), scalar numbers (float or
/// integer). Series: every 1-D numeric dataset under /series whose length equals /series/time's
/// (2-D datasets and vx_profile_z are skipped). Throws UsageError when the file cannot be opened as
/// HDF5, is not a run (no /series/time), lacks /series/strain, or a series holds NaN/inf.
RunSeries read_run_h5(const std::string& path, const StrictSeries& strict = {});

/// Reads a series TSV: provenance keys that are contract numbers are parsed as numbers, the others
/// kept as strings; every column is a series and must be numeric and finite; `time` and `strain`
/// are required. A `# stopped: ...` line after the rows (shear-sim stopped by a signal: the series
/// is cut short) is kept as the string "stopped". Errors (UsageError) name the source, line and
/// column.
RunSeries read_run_tsv(std::istream& in, const std::string& source,
                       const StrictSeries& strict = {});

/// Reads a run from a path: "-" is a series TSV on stdin, a file with the HDF5 signature is a
/// run.h5, anything else a series TSV.
RunSeries read_run(const std::string& path, const StrictSeries& strict = {});

}  // namespace polyshear::io
