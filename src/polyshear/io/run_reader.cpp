#include "polyshear/io/run_reader.h"

#include <hdf5.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>

#include "polyshear/core/errors.h"
#include "polyshear/io/tsv.h"

namespace polyshear::io {

const std::vector<std::string>& run_string_attributes() {
  static const std::vector<std::string> v{"dist", "run_id", "version", "command"};
  return v;
}

const std::vector<std::string>& run_number_attributes() {
  static const std::vector<std::string> v{"eta",     "dmin",  "dmax", "mu_p", "en",  "kt_ratio",
                                          "density", "pressure", "rate", "kn", "kappa", "dt",
                                          "n_particles", "seed", "d_mean", "d_aw", "S_v", "delta_v",
                                          "I_GVD", "lx", "ly"};
  return v;
}

const std::vector<std::string>& run_series_names() {
  static const std::vector<std::string> v{
      "time",    "strain",   "height",  "phi_s",   "sigma_xx", "sigma_yy", "sigma_zz",
      "sigma_xy", "sigma_xz", "sigma_yz", "tau",   "sigma_n",  "mu_eff",   "Z_c",
      "Z_c2",    "rattler_vol_frac", "T_g", "d_ac", "kinetic_energy", "max_overlap"};
  return v;
}

const std::vector<double>* RunSeries::find(const std::string& name) const {
  for (std::size_t i = 0; i < names.size(); ++i)
    if (names[i] == name) return &values[i];
  return nullptr;
}

double RunSeries::number(const std::string& key) const {
  const auto it = numbers.find(key);
  return it == numbers.end() ? std::numeric_limits<double>::quiet_NaN() : it->second;
}

std::string RunSeries::string(const std::string& key) const {
  const auto it = strings.find(key);
  return it == strings.end() ? std::string() : it->second;
}

bool is_hdf5_file(const std::string& path) {
  static const unsigned char sig[8] = {0x89, 'H', 'D', 'F', '\r', '\n', 0x1a, '\n'};
  std::ifstream f(path, std::ios::binary);
  if (!f) return false;
  for (std::streamoff off = 0; off <= (1 << 20); off = off ? 2 * off : 512) {
    f.clear();
    f.seekg(off);
    unsigned char buf[8];
    if (!f.read(reinterpret_cast<char*>(buf), 8)) return false;
    if (std::memcmp(buf, sig, 8) == 0) return true;
  }
  return false;
}

namespace {

// ---------------------------------------------------------------------------------------------
// HDF5 helpers
// ---------------------------------------------------------------------------------------------

/// Closes an HDF5 identifier with the matching function when it goes out of scope.
class Handle {
 public:
  using Closer = herr_t (*)(hid_t);
  Handle(hid_t id, Closer c) : id_(id), close_(c) {}
  ~Handle() {
    if (id_ >= 0) close_(id_);
  }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  hid_t get() const { return id_; }
  bool ok() const { return id_ >= 0; }

 private:
  hid_t id_;
  Closer close_;
};

/// Silences HDF5's automatic error stack printing for the lifetime of the object.
class QuietHdf5 {
 public:
  QuietHdf5() {
    H5Eget_auto2(H5E_DEFAULT, &func_, &data_);
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  }
  ~QuietHdf5() { H5Eset_auto2(H5E_DEFAULT, func_, data_); }
  QuietHdf5(const QuietHdf5&) = delete;
  QuietHdf5& operator=(const QuietHdf5&) = delete;

 private:
  H5E_auto2_t func_ = nullptr;
  void* data_ = nullptr;
};

struct AttrVisit {
  RunSeries* run;
};

herr_t visit_attribute(hid_t loc, const char* name, const H5A_info_t*, void* op) {
  auto* v = static_cast<AttrVisit*>(op);
  Handle attr(H5Aopen(loc, name, H5P_DEFAULT), H5Aclose);
  if (!attr.ok()) return 0;
  Handle type(H5Aget_type(attr.get()), H5Tclose);
  Handle space(H5Aget_space(attr.get()), H5Sclose);
  if (!type.ok() || !space.ok()) return 0;
  if (H5Sget_simple_extent_npoints(space.get()) != 1) return 0;  // arrays are free-form extras
  const H5T_class_t cls = H5Tget_class(type.get());
  if (cls == H5T_FLOAT || cls == H5T_INTEGER) {
    double x = 0;
    if (H5Aread(attr.get(), H5T_NATIVE_DOUBLE, &x) >= 0) v->run->numbers[name] = x;
  } else if (cls == H5T_STRING) {
    if (H5Tis_variable_str(type.get()) > 0) {
      Handle mem(H5Tcopy(H5T_C_S1), H5Tclose);
      H5Tset_size(mem.get(), H5T_VARIABLE);
      // HDF5 converts no string between character sets: read in the file's (ASCII or UTF-8).
      H5Tset_cset(mem.get(), H5Tget_cset(type.get()));
      char* s = nullptr;
      if (H5Aread(attr.get(), mem.get(), &s) >= 0 && s) {
        v->run->strings[name] = s;
        H5free_memory(s);
      }
    } else {
      const std::size_t size = H5Tget_size(type.get());
      Handle mem(H5Tcopy(H5T_C_S1), H5Tclose);
      H5Tset_size(mem.get(), size);
      H5Tset_cset(mem.get(), H5Tget_cset(type.get()));
      std::string buf(size, '\0');
      if (H5Aread(attr.get(), mem.get(), buf.data()) >= 0) {
        const auto nul = buf.find('\0');
        if (nul != std::string::npos) buf.resize(nul);
        while (!buf.empty() && buf.back() == ' ') buf.pop_back();  // space-padded strings
        v->run->strings[name] = buf;
      }
    }
  }
  return 0;
}

herr_t collect_link(hid_t, const char* name, const H5L_info_t*, void* op) {
  static_cast<std::vector<std::string>*>(op)->push_back(name);
  return 0;
}

// Reads a 1-D numeric dataset; returns false (and leaves out empty) when it is not one.
bool read_1d(hid_t group, const std::string& name, std::vector<double>& out) {
  Handle ds(H5Dopen2(group, name.c_str(), H5P_DEFAULT), H5Dclose);
  if (!ds.ok()) return false;
  Handle type(H5Dget_type(ds.get()), H5Tclose);
  const H5T_class_t cls = H5Tget_class(type.get());
  if (cls != H5T_FLOAT && cls != H5T_INTEGER) return false;
  Handle space(H5Dget_space(ds.get()), H5Sclose);
  if (H5Sget_simple_extent_ndims(space.get()) != 1) return false;
  hsize_t dim = 0;
  H5Sget_simple_extent_dims(space.get(), &dim, nullptr);
  out.assign(static_cast<std::size_t>(dim), 0.0);
  if (dim > 0 && H5Dread(ds.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()) < 0)
    throw RuntimeFailure("cannot read dataset /series/" + name);
  return true;
}

bool is_strict(const StrictSeries& strict, const std::string& name) {
  return strict.empty() || name == "time" || name == "strain" ||
         std::find(strict.begin(), strict.end(), name) != strict.end();
}

// A value the run may hold: finite, or NaN in a series that is not strict.
bool acceptable(double v, const StrictSeries& strict, const std::string& name) {
  return std::isfinite(v) || (std::isnan(v) && !is_strict(strict, name));
}

void check_finite_h5(const RunSeries& r, const StrictSeries& strict) {
  for (std::size_t k = 0; k < r.names.size(); ++k)
    for (std::size_t i = 0; i < r.values[k].size(); ++i)
      if (!acceptable(r.values[k][i], strict, r.names[k]))
        throw UsageError(r.source + ": /series/" + r.names[k] + "[" + std::to_string(i) + "] is " +
                         format_number(r.values[k][i]) + "; series must be finite");
}

}  // namespace

RunSeries read_run_h5(const std::string& path, const StrictSeries& strict) {
  QuietHdf5 quiet;
  RunSeries r;
  r.source = path;
  Handle file(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
  if (!file.ok()) throw UsageError(path + ": cannot open as an HDF5 file");
  if (H5Lexists(file.get(), "series", H5P_DEFAULT) <= 0 ||
      H5Lexists(file.get(), "series/time", H5P_DEFAULT) <= 0)
    throw UsageError(path + ": not a run: the HDF5 file has no /series/time dataset");

  Handle root(H5Gopen2(file.get(), "/", H5P_DEFAULT), H5Gclose);
  AttrVisit av{&r};
  hsize_t idx = 0;
  H5Aiterate2(root.get(), H5_INDEX_NAME, H5_ITER_INC, &idx, visit_attribute, &av);

  Handle series(H5Gopen2(file.get(), "series", H5P_DEFAULT), H5Gclose);
  if (!series.ok()) throw UsageError(path + ": not a run: /series is not a group");
  std::vector<double> time;
  if (!read_1d(series.get(), "time", time))
    throw UsageError(path + ": not a run: /series/time is not a 1-D numeric dataset");
  std::vector<std::string> links;
  idx = 0;
  H5Literate(series.get(), H5_INDEX_NAME, H5_ITER_INC, &idx, collect_link, &links);
  r.names.push_back("time");
  r.values.push_back(time);
  for (const auto& name : links) {
    if (name == "time" || name == "vx_profile_z") continue;
    std::vector<double> v;
    if (!read_1d(series.get(), name, v) || v.size() != time.size()) continue;
    r.names.push_back(name);
    r.values.push_back(std::move(v));
  }
  if (!r.find("strain")) throw UsageError(path + ": /series/strain is missing (required with /series/time)");
  check_finite_h5(r, strict);
  return r;
}

RunSeries read_run_tsv(std::istream& in, const std::string& source, const StrictSeries& strict) {
  const Table t = read_tsv(in, source);
  RunSeries r;
  r.source = source;
  const auto& numeric = run_number_attributes();
  for (const auto& [k, v] : t.meta) {
    if (std::find(numeric.begin(), numeric.end(), k) != numeric.end()) {
      double x = 0;
      if (!parse_double(v, x))
        throw UsageError(source + ": provenance line '# " + k + ": " + v + "' is not a number");
      r.numbers[k] = x;
    } else if (!r.strings.count(k)) {
      r.strings[k] = v;  // the first occurrence wins (tool provenance may repeat version/command)
    }
  }
  // shear-sim's last line when a signal stopped the run (the series is cut short).
  for (const auto& [k, v] : t.trailer)
    if (k == "stopped") r.strings["stopped"] = v;
  t.require_column("time");
  t.require_column("strain");
  for (std::size_t c = 0; c < t.columns.size(); ++c) {
    const std::string& name = t.columns[c];
    if (name.empty()) throw UsageError(source + ": header column " + std::to_string(c + 1) + " has no name");
    if (r.find(name)) throw UsageError(source + ": column '" + name + "' appears twice in the header");
    std::vector<double> v(t.rows.size());
    for (std::size_t i = 0; i < t.rows.size(); ++i) {
      v[i] = t.number(i, c);
      if (!acceptable(v[i], strict, name))
        throw UsageError(source + ":" + std::to_string(t.line_of_row[i]) + ": column '" + name + "' is " +
                         format_number(v[i]) + "; series must be finite");
    }
    r.names.push_back(name);
    r.values.push_back(std::move(v));
  }
  r.line_of_sample = t.line_of_row;
  return r;
}

RunSeries read_run(const std::string& path, const StrictSeries& strict) {
  if (path == "-") return read_run_tsv(std::cin, "stdin", strict);
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw UsageError(path + ": is a directory, not a run");
  if (is_hdf5_file(path)) return read_run_h5(path, strict);
  std::ifstream f(path, std::ios::binary);
  if (!f) throw UsageError(path + ": cannot open for reading");
  char head[4096];
  f.read(head, sizeof head);
  if (std::memchr(head, '\0', static_cast<std::size_t>(f.gcount())))
    throw UsageError(path + ": binary data that is not HDF5: neither a run.h5 nor a series TSV");
  f.clear();
  f.seekg(0);
  return read_run_tsv(f, path, strict);
}

}  // namespace polyshear::io
