// shear-sim end to end (issue 3, tests 7 and 8): byte-identical series for the same inputs and
// seed; checkpoint, interruption (simulated and real SIGTERM) and resume give the same series as
// an uninterrupted run; every refused parameter exits 2 with a message naming the flag.
#include <doctest/doctest.h>

#include <csignal>
#include <string>
#include <thread>
#include <chrono>

#include <hdf5.h>

#include <cstring>
#include <vector>

#include "support.h"

using namespace polyshear;

namespace {

std::string data_lines(const std::string& text) {
  std::string out, line;
  std::size_t pos = 0;
  while (pos < text.size()) {
    std::size_t e = text.find('\n', pos);
    if (e == std::string::npos) e = text.size();
    line = text.substr(pos, e - pos);
    if (!line.empty() && line[0] != '#') out += line + "\n";
    pos = e + 1;
  }
  return out;
}

// The series of an output file: for run.h5 (HDF5) every dataset under /series, bit for bit; for
// a text output the data lines (the provenance lines carry the command line, which differs).
herr_t collect_name(hid_t, const char* name, const H5L_info_t*, void* data) {
  static_cast<std::vector<std::string>*>(data)->push_back(name);
  return 0;
}
std::string series_of(const std::string& path) {
  const std::string text = test::slurp(path);
  if (text.compare(0, 4, "\x89HDF") != 0) return data_lines(text);
  std::string out;
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  REQUIRE(f >= 0);
  const hid_t g = H5Gopen2(f, "/series", H5P_DEFAULT);
  REQUIRE(g >= 0);
  std::vector<std::string> names;
  H5Literate(g, H5_INDEX_NAME, H5_ITER_INC, nullptr, collect_name, &names);
  for (const auto& n : names) {
    const hid_t d = H5Dopen2(g, n.c_str(), H5P_DEFAULT);
    const hid_t sp = H5Dget_space(d);
    std::vector<double> v(static_cast<std::size_t>(H5Sget_simple_extent_npoints(sp)));
    if (!v.empty()) H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
    out += n + ":";
    out.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(double));
    H5Sclose(sp);
    H5Dclose(d);
  }
  H5Gclose(g);
  H5Fclose(f);
  REQUIRE(names.size() > 20);
  return out;
}

long long total_steps(const std::string& err) {
  const auto k = err.find(": done: ");
  if (k == std::string::npos) return -1;
  return std::stoll(err.substr(k + 8));
}

// The state fingerprint at the end of the summary line ("; state H", 16 hex digits; "" if none).
std::string state_of(const std::string& err) {
  const auto k = err.find("; state ");
  if (k == std::string::npos) return "";
  const std::string h = err.substr(k + 8, 16);
  return h.find_first_not_of("0123456789abcdef") == std::string::npos ? h : "";
}

struct Setup {
  test::TempDir dir;
  std::string diam, base;
  explicit Setup(int n = 120) {
    diam = dir.file("d.tsv");
    const auto r = test::run(test::tool("gsd-gen") + " --dist D1 --eta 1 --dmin 0.008 --dmax 0.012 -n " + std::to_string(n) + " --seed 4 -o " + diam);
    REQUIRE(r.status == 0);
    base = test::tool("shear-sim") + " --diameters " + diam +
           " --pressure 1000 --rate 3.16 --kappa 1000 --output-every 0.02 --seed 2 --quiet";
  }
};

}  // namespace

TEST_SUITE("cli/shear-sim") {
  TEST_CASE("test 7: same inputs and seed give byte-identical series; resume equals an uninterrupted run") {
    Setup s;
    const std::string cmd = s.base + " --strain 0.2 --tsv --run-id r";
    // The same command line in two directories.
    const auto a = test::run("cd " + s.dir.path + " && mkdir a b && cd a && " + cmd + " -o run.out");
    REQUIRE(a.status == 0);
    const auto b = test::run("cd " + s.dir.file("b") + " && " + cmd + " -o run.out");
    REQUIRE(b.status == 0);
    CHECK(a.out == b.out);  // whole stdout, provenance included
    CHECK(data_lines(a.out).size() > 100);
    CHECK(test::slurp(s.dir.file("a/run.out")) == test::slurp(s.dir.file("b/run.out")));
    // summary line on stderr
    CHECK(a.err.find("particle-steps/s") != std::string::npos);
    CHECK(a.err.find("neighbour rebuilds") != std::string::npos);
    {
      // The time split times disjoint parts of the shear phase (walls apart from the rest), so
      // the remainder "other" is not negative beyond the rounding of six %.1f values.
      const auto k = a.err.find(" other ");
      REQUIRE(k != std::string::npos);
      CHECK(std::stod(a.err.substr(k + 7)) >= -0.3);
    }
    const long long n = total_steps(a.err);
    REQUIRE(n > 1000);
    // Interrupt once during compaction and once during shear, then resume.
    for (long long stop : {n / 3, n - 1000}) {
      CAPTURE(stop);
      const std::string ck = s.dir.file("c.ckpt");
      const auto c = test::run(cmd + " --checkpoint " + ck + " --stop-after-steps " + std::to_string(stop) +
                               " -o " + s.dir.file("c.out"));
      CHECK(c.status == 143);
      CHECK(c.err.find("checkpoint written") != std::string::npos);
      // the series on stdout says that it is cut short, and steady-extract refuses it
      CHECK(c.out.find("\n# stopped: signal 15 at step " + std::to_string(stop)) != std::string::npos);
      {
        const std::string cut = s.dir.file("cut.tsv");
        test::write_text(cut, c.out);
        const auto e = test::run(test::tool("steady-extract") + " " + cut);
        CHECK(e.status == 2);
        CHECK(e.err.find("stopped before its end") != std::string::npos);
      }
      const auto r = test::run(test::tool("shear-sim") + " --resume " + ck + " --quiet --tsv -o " + s.dir.file("c.out"));
      REQUIRE(r.status == 0);
      CHECK(data_lines(r.out) == data_lines(a.out));
      CHECK(series_of(s.dir.file("c.out")) == series_of(s.dir.file("a/run.out")));
      // and the resumed run ends in the same bits (the summary's state fingerprint)
      CHECK(state_of(r.err) == state_of(a.err));
    }
    CHECK(state_of(a.err).size() == 16);
    CHECK(state_of(a.err) == state_of(b.err));
  }

  TEST_CASE("test 7: a real SIGTERM writes a checkpoint, exits 143, and the resumed run matches") {
    Setup s(600);
    const std::string cmd = s.base + " --strain 0.3 --tsv";
    const std::string ck = s.dir.file("k.ckpt");
    // Start in the background with checkpoints every 0.3 s of wall time; send SIGTERM as soon as
    // the first periodic checkpoint exists (the run is then well under way and far from its end).
    const auto k = test::run(cmd + " --checkpoint " + ck + " --checkpoint-every 0.3 > " + s.dir.file("k.out") +
                             " & pid=$!; while [ ! -f " + ck + " ]; do sleep 0.05; done; kill -TERM $pid; wait $pid; echo rc=$?");
    CHECK(k.out.find("rc=143") != std::string::npos);
    CHECK(k.err.find("signal 15: checkpoint written") != std::string::npos);
    const auto r = test::run(test::tool("shear-sim") + " --resume " + ck + " --quiet --tsv");
    REQUIRE(r.status == 0);
    const auto ref = test::run(cmd);
    REQUIRE(ref.status == 0);
    CHECK(data_lines(r.out) == data_lines(ref.out));
  }

  TEST_CASE("test 8: every refused parameter exits 2 and names the flag") {
    Setup s;
    const std::string ok = " --strain 0.1";
    const std::pair<std::string, std::string> bad[] = {
        {" --en 0", "--en"},
        {" --en 1.5", "--en"},
        {" --mu 5e-5", "--mu"},
        {" --mu -0.1", "--mu"},
        {" --kt-ratio 0", "--kt-ratio"},
        {" --dt-frac 0.5", "--dt-frac"},
        {" --dt-frac 0", "--dt-frac"},
        {" --density -2500", "--density"},
        {" --kn 1e5", "--kn"},  // together with --kappa in base
        {" --lx 0.001", "--lx"},
        {" --ly 0", "--ly"},
        {" --tooth-height -1", "--tooth-height"},
        {" --tooth-length 0", "--tooth-length"},
        {" --tooth-apex 2", "--tooth-apex"},
        {" --output-every 0", "--output-every"},
        {" --margin -0.01", "--margin"},
        {" --threads 0", "--threads"},
        {" --checkpoint-every 0", "--checkpoint-every"},
        {" --steps 100", "--strain and --steps"},
        {" --phi-init 0.9", "--phi-init"},
        {" --skin -1", "--skin"},
        {" --kappa 5", "--kappa"},
        // NaN is never "not given" (several options use it as their unset default)
        {" --margin nan", "--margin"},
        {" --skin NaN", "--skin"},
        {" --servo-tau nan", "--servo-tau"},
        {" --tooth-length -nan", "--tooth-length"},
        {" --steps -3", "--steps"},
        {" --stop-after-steps 0", "--stop-after-steps"},
        {" --seed -1", "--seed"},
        // an output file whose directory does not exist: refused before the first step
        {" -o /nonexistent-dir/r.h5", "/nonexistent-dir"},
        {" --checkpoint /nonexistent-dir/r.ckpt", "--checkpoint"},
    };
    for (const auto& [args, flag] : bad) {
      CAPTURE(args);
      const auto r = test::run(s.base + ok + args);
      CHECK(r.status == 2);
      CHECK(r.err.find("shear-sim: error:") != std::string::npos);
      CHECK(r.err.find(flag) != std::string::npos);
    }
    const std::string nop = test::tool("shear-sim") + " --diameters " + s.diam + " --rate 1 --strain 1";
    auto r = test::run(nop);
    CHECK(r.status == 2);
    CHECK(r.err.find("--pressure") != std::string::npos);
    r = test::run(test::tool("shear-sim") + " --diameters " + s.diam + " --pressure 1000 --strain 1");
    CHECK(r.status == 2);
    CHECK(r.err.find("--rate") != std::string::npos);
    r = test::run(test::tool("shear-sim") + " --diameters " + s.diam + " --pressure 1000 --rate 1");
    CHECK(r.status == 2);
    CHECK(r.err.find("--strain") != std::string::npos);
    r = test::run("printf 'd\\n0.01\\n-0.01\\n' | " + test::tool("shear-sim") + " --diameters - --pressure 1000 --rate 1 --strain 1");
    CHECK(r.status == 2);
    CHECK(r.err.find("stdin:3") != std::string::npos);
    r = test::run("printf 'x\\n0.01\\n' | " + test::tool("shear-sim") + " --diameters - --pressure 1000 --rate 1 --strain 1");
    CHECK(r.status == 2);
    CHECK(r.err.find("'d'") != std::string::npos);
    r = test::run(test::tool("shear-sim") + " --pressure 1000 --rate 1 --strain 1");
    CHECK(r.status == 2);
    CHECK(r.err.find("--diameters") != std::string::npos);
    r = test::run(test::tool("shear-sim") + " --diameters " + s.diam + " --pressure 1000 --rate 1 --strain 1 --kn 20");
    CHECK(r.status == 2);
    CHECK(r.err.find("--kn: implies kappa") != std::string::npos);
    r = test::run(test::tool("shear-sim") + " --resume " + s.diam);
    CHECK(r.status == 2);  // not a checkpoint: bad input
    CHECK(r.err.find("--resume") != std::string::npos);
    r = test::run(test::tool("shear-sim") + " --resume " + s.dir.file("missing.ckpt"));
    CHECK(r.status == 2);
    CHECK(r.err.find("cannot open") != std::string::npos);
    {
      // a checkpoint cut short
      const std::string ck = s.dir.file("t.ckpt");
      REQUIRE(test::run(s.base + ok + " --checkpoint " + ck).status == 0);
      test::write_text(s.dir.file("t2.ckpt"), test::slurp(ck).substr(0, 1000));
      r = test::run(test::tool("shear-sim") + " --resume " + s.dir.file("t2.ckpt"));
      CHECK(r.status == 2);
      CHECK(r.err.find("--resume") != std::string::npos);
    }
    // Too few grains for the measuring slab: refused before the compaction, naming the inputs.
    r = test::run("printf 'd\\n0.01\\n0.01\\n0.012\\n' | " + test::tool("shear-sim") +
                  " --diameters - --pressure 1000 --rate 1 --strain 1 --kappa 1000");
    CHECK(r.status == 2);
    CHECK(r.err.find("measuring slab would be empty") != std::string::npos);
    CHECK(r.err.find("--margin") != std::string::npos);
    // 160 grains of the D3 law on [3.16, 10] cm in the default 5 d_max box: compacted, they stand
    // 0.097 m between the tooth tips, below 2 --margin = 0.196 m (the run used to find that after
    // 527616 compaction steps and exit 1); at solid fraction 0.5 they would stand 0.136 m.
    r = test::run(test::tool("gsd-gen") + " --dist D3 --eta 1 --dmin 0.0316 --dmax 0.1 -n 160 --seed 1 | " +
                  test::tool("shear-sim") + " --diameters - --pressure 1000 --rate 1 --steps 50 --tsv");
    CHECK(r.status == 2);
    CHECK(r.err.find("160 grains") != std::string::npos);
    CHECK(r.err.find("measuring slab would be empty") != std::string::npos);
    // A run that writes nothing is warned about.
    r = test::run(s.base + " --steps 20");
    CHECK(r.status == 0);
    CHECK(r.err.find("writes no results") != std::string::npos);
    r = test::run(test::tool("shear-sim") + " --help");
    CHECK(r.status == 0);
    CHECK(r.out.find("--checkpoint-every") != std::string::npos);
  }
}
