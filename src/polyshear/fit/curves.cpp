#include "polyshear/fit/curves.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <ostream>

#include "polyshear/core/errors.h"
#include "polyshear/io/atomic_file.h"

namespace polyshear::fit {

namespace {

using io::format_number;

std::vector<double> geomspace(double a, double b, int n) {
  std::vector<double> x(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) x[static_cast<std::size_t>(i)] = a * std::pow(b / a, i / double(n - 1));
  return x;
}

void make_dir(const std::string& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec || !std::filesystem::is_directory(dir))
    throw RuntimeFailure("--curves " + dir + ": cannot create directory (" + ec.message() + ")");
}

template <class Body>
void file(const std::string& dir, const std::string& name, const io::Provenance& prov,
          const std::vector<std::string>& header, Body&& body) {
  io::AtomicFile f(dir + "/" + name);
  io::write_provenance(f.stream(), prov);
  io::write_row(f.stream(), header);
  body(f.stream());
  f.commit();
}

void covariance_file(const std::string& dir, const BootstrapResult& b, const io::Provenance& prov) {
  file(dir, "covariance_check.tsv", prov,
       {"name", "group", "value", "err_boot", "err_cov", "ratio", "scale"}, [&](std::ostream& os) {
         for (const auto& s : b.rows) {
           if (s.c.fixed) continue;
           io::write_row(os, {s.c.name, s.c.group, format_number(s.c.value), format_number(s.err_unscaled),
                              format_number(s.c.err_cov), format_number(s.err_unscaled / s.c.err_cov),
                              format_number(s.c.scale)});
         }
       });
}

}  // namespace

void write_constants(std::ostream& os, const BootstrapResult& b, const io::Provenance& prov) {
  io::write_provenance(os, prov);
  io::write_row(os, {"name", "value", "err", "ci_low", "ci_high", "n", "group", "fixed"});
  for (const auto& s : b.rows)
    io::write_row(os, {s.c.name, format_number(s.c.value), format_number(s.err), format_number(s.ci_low),
                       format_number(s.ci_high), std::to_string(s.c.n), s.c.group, s.c.fixed ? "1" : "0"});
}

void write_curves(const std::string& dir, const Dataset& d, const Analysis& a, const Options& opt,
                  const BootstrapResult& b, const io::Provenance& prov) {
  make_dir(dir);
  const std::size_t G = d.groups.size();
  file(dir, "groups.tsv", prov,
       {"group_index", "group", "dist", "eta", "dmin", "dmax", "mu_p", "n_runs", "I_GVD", "phi_c",
        "phi_c_err_cov", "n_eta", "A_eta"},
       [&](std::ostream& os) {
         for (std::size_t g = 0; g < G; ++g) {
           const auto& gr = d.groups[g];
           const auto& f = a.phic[g];
           io::write_row(os, {std::to_string(g), gr.label, gr.dist, gr.eta, gr.dmin, gr.dmax, gr.mu_p,
                              std::to_string(gr.rows.size()), format_number(a.group_IGVD[g]),
                              format_number(f.phi_c), format_number(f.phi_c_err), format_number(f.n),
                              format_number(f.A)});
         }
       });
  file(dir, "points.tsv", prov,
       {"group_index", "mu_p", "I_cw", "I_ca", "phi_s", "phi_c", "phi_ratio", "eta_eff", "eta_lin", "dphi",
        "mu_eff", "d_aw", "d_ac", "theta", "Z_c", "Z_c2", "rattler_vol_frac"},
       [&](std::ostream& os) {
         for (const auto& r : d.runs) {
           const auto& f = a.phic[r.group];
           const double theta = r.T_g / ((r.rate * r.d_aw) * (r.rate * r.d_aw));
           os << r.group << '\t';
           io::write_number_row(os, {r.mu_p, r.I_cw, r.I_ca, r.phi_s, f.phi_c, r.phi_s / f.phi_c, r.eta_eff,
                                     std::pow(r.eta_eff, -1.0 / f.n), f.phi_c - r.phi_s, r.mu_eff, r.d_aw,
                                     r.d_ac, theta, r.Z_c, r.Z_c2, r.rattler_vol_frac});
         }
       });
  file(dir, "eta_phi.tsv", prov, {"group_index", "phi_s", "dphi", "eta_fit", "eta_lin_fit"}, [&](std::ostream& os) {
    for (std::size_t g = 0; g < G; ++g) {
      const auto& f = a.phic[g];
      double lo = f.phi_c;
      for (std::size_t k : d.groups[g].rows) lo = std::min(lo, d.runs[k].phi_s);
      const double span = f.phi_c - lo;
      lo -= 0.05 * span;
      for (int i = 0; i < 100; ++i) {
        const double phi = lo + (f.phi_c - lo) * i / 100.0;
        const double dphi = f.phi_c - phi;
        os << g << '\t';
        io::write_number_row(os, {phi, dphi, eta_model(f.A, f.phi_c, f.n, phi), std::pow(f.A, -1.0 / f.n) * dphi});
      }
    }
  });
  double Imin = 1e300, Imax = 0;
  for (const auto& r : d.runs) {
    Imin = std::min({Imin, r.I_cw, r.I_ca});
    Imax = std::max({Imax, r.I_cw, r.I_ca});
  }
  const auto Igrid = geomspace(Imin / 3, Imax * 3, 200);
  file(dir, "phi_ratio.tsv", prov, {"I_cw", "phi_ratio_fit"}, [&](std::ostream& os) {
    for (double I : Igrid) io::write_number_row(os, {I, phi_ratio_model(a.alpha.p[0], I)});
  });
  file(dir, "mu_I.tsv", prov, {"I", "mu_Icw_fit", "mu_Ica_fit"}, [&](std::ostream& os) {
    const auto& c = a.mu_cw.lsq.p;
    const auto& w = a.mu_ca.lsq.p;
    for (double I : Igrid) io::write_number_row(os, {I, mu_model(c[0], c[1], c[2], I), mu_model(w[0], w[1], w[2], I)});
  });
  if (a.have_dac) {
    double lo = 1e300, hi = 0;
    for (const auto& r : d.runs) {
      lo = std::min(lo, r.d_aw);
      hi = std::max(hi, r.d_aw);
    }
    file(dir, "dac_daw.tsv", prov, {"d_aw", "d_ac_fit"}, [&](std::ostream& os) {
      for (int i = 0; i <= 50; ++i) {
        const double x = lo + (hi - lo) * (i / 50.0 * 1.2 - 0.1);
        io::write_number_row(os, {x, a.dac.lsq.p[0] + a.dac.lsq.p[1] * x});
      }
    });
  }
  if (a.have_T) {
    double lo = 1e300, hi = 0;
    for (std::size_t k : a.T_rows) {
      const double x = a.phic[d.runs[k].group].phi_c - d.runs[k].phi_s;
      lo = std::min(lo, x);
      hi = std::max(hi, x);
    }
    file(dir, "T_g.tsv", prov, {"dphi", "theta_fit"}, [&](std::ostream& os) {
      for (double x : geomspace(lo / 2, hi * 2, 200)) io::write_number_row(os, {x, temperature_model(a.T.C, a.T.nu, x)});
    });
  }
  if (a.have_igvd) file(dir, "phic_IGVD.tsv", prov, {"mu_p", "I_GVD", "phi_c_fit"}, [&](std::ostream& os) {
    double hi = 1;
    for (double x : a.group_IGVD) hi = std::max(hi, x);
    std::vector<double> grid = {0.0};
    for (double x : geomspace(1e-3, hi * 3, 200)) grid.push_back(x);
    for (std::size_t k = 0; k < d.frictions.size(); ++k)
      for (double x : grid) {
        os << d.frictions[k] << '\t';
        io::write_number_row(os, {x, phic_model(a.igvd.phi_c0[k], a.igvd.beta, a.igvd.I_g0, x)});
      }
  });
  (void)opt;
  covariance_file(dir, b, prov);
}

void write_rcp_curves(const std::string& dir, const RcpData& r, const PhicIgvdFit& f,
                      const BootstrapResult& b, const io::Provenance& prov) {
  make_dir(dir);
  double hi = 1;
  for (double x : r.I_GVD) hi = std::max(hi, x);
  file(dir, "rcp_IGVD.tsv", prov, {"I_GVD", "phi_rcp_fit"}, [&](std::ostream& os) {
    io::write_number_row(os, {0.0, phic_model(f.phi_c0[0], f.beta, f.I_g0, 0.0)});
    for (double x : geomspace(1e-3, hi * 3, 200)) io::write_number_row(os, {x, phic_model(f.phi_c0[0], f.beta, f.I_g0, x)});
  });
  covariance_file(dir, b, prov);
}

}  // namespace polyshear::fit
