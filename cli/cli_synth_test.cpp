// Runs the built `windlog synth` and checks its CSV (docs/synthesis.md).
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "tests/paths.hpp"
#include "wind/spectral_test_support.hpp"

namespace {

const std::string kWindlog = windlog::tests::kWindlog;

struct TempDir {
  std::filesystem::path path;
  TempDir() {
    std::string tmpl = (std::filesystem::temp_directory_path() / "windlog-synth-XXXXXX").string();
    path = mkdtemp(tmpl.data());
  }
  ~TempDir() { std::filesystem::remove_all(path); }
  std::string file(const std::string& name) const { return (path / name).string(); }
};

// Exit status of `windlog synth ARGS`, stderr discarded.
int synth(const std::string& args) {
  const std::string cmd = kWindlog + " synth " + args + " 2>/dev/null";
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

struct Csv {
  std::vector<std::string> header;
  std::vector<std::vector<double>> columns;
  std::vector<double> column(const std::string& name) const {
    for (std::size_t i = 0; i < header.size(); ++i)
      if (header[i] == name) return columns[i];
    ADD_FAILURE() << "no column " << name;
    return {};
  }
};

Csv read_csv(const std::string& path) {
  Csv csv;
  std::ifstream in(path);
  std::string line, field;
  std::getline(in, line);
  std::stringstream h(line);
  while (std::getline(h, field, ',')) csv.header.push_back(field);
  csv.columns.resize(csv.header.size());
  while (std::getline(in, line)) {
    std::stringstream r(line);
    for (std::size_t i = 0; i < csv.header.size() && std::getline(r, field, ','); ++i)
      csv.columns[i].push_back(std::stod(field));
  }
  return csv;
}

double mean(const std::vector<double>& x) {
  double s = 0;
  for (double v : x) s += v;
  return s / static_cast<double>(x.size());
}

using windlog::wind::testing::correlation;

// The CSV rounds to 4 decimals; the mean of N of them is exact to that.
constexpr double kMeanTolerance = 1e-3;

TEST(CliSynth, PresetWritesTheDocumentedColumns) {
  TempDir dir;
  const std::string out = dir.file("field.csv");
  ASSERT_EQ(synth("--preset case1 --points 3 --samples 1024 --dt 0.5 --seed 4 --out " + out), 0);
  const Csv csv = read_csv(out);
  const std::vector<std::string> expected = {"t_s", "u0", "u1", "u2", "v0", "v1", "v2"};
  EXPECT_EQ(csv.header, expected);
  const auto t = csv.column("t_s");
  ASSERT_EQ(t.size(), 1024u);
  EXPECT_DOUBLE_EQ(t[0], 0.0);
  EXPECT_NEAR(t[1023], 1023 * 0.5, 1e-9);
  // u carries Table 1's mean (3.81 m/s); v is a zero-mean fluctuation.
  EXPECT_NEAR(mean(csv.column("u1")), 3.81, kMeanTolerance);
  EXPECT_NEAR(mean(csv.column("v2")), 0.0, kMeanTolerance);
}

TEST(CliSynth, SeedMakesOutputReproducible) {
  TempDir dir;
  const std::string common = "--preset case2 --points 2 --samples 256 --out ";
  ASSERT_EQ(synth("--seed 5 " + common + dir.file("a.csv")), 0);
  ASSERT_EQ(synth("--seed 5 " + common + dir.file("b.csv")), 0);
  ASSERT_EQ(synth("--seed 6 " + common + dir.file("c.csv")), 0);
  auto slurp = [](const std::string& p) {
    std::ifstream in(p);
    std::stringstream all;
    all << in.rdbuf();
    return all.str();
  };
  EXPECT_EQ(slurp(dir.file("a.csv")), slurp(dir.file("b.csv")));
  EXPECT_NE(slurp(dir.file("a.csv")), slurp(dir.file("c.csv")));
}

TEST(CliSynth, ExplicitParamsAndTargetHeight) {
  TempDir dir;
  const std::string out = dir.file("p.csv");
  // Case 1's Table 3 fit given by hand, scaled from 3 m to 0.5 m grass height with alpha for
  // z0 = 0.3 m (nearest Table 2 terrain: suburban, alpha = 0.22).
  ASSERT_EQ(synth("--params 83762,20941,1.78,1.57,2.1 --mean 3.81 --sigma 1.1 --height 3 "
                  "--roughness 0.3 --points 2 --samples 512 --target-height 0.5 --out " +
                  out),
            0);
  const Csv csv = read_csv(out);
  EXPECT_NEAR(mean(csv.column("u0")), 3.81 * std::pow(0.5 / 3.0, 0.22), kMeanTolerance);
}

TEST(CliSynth, MeasuredLowBandIsSharedByEveryPoint) {
  TempDir dir;
  const std::string measured = dir.file("measured.csv");
  {
    std::ofstream m(measured);
    m << "t_s,speed_ms\n";
    for (int k = 0; k < 1024; ++k)  // a 2 m/s swell at 5/1024 Hz, far below the cut-off
      m << k << "," << 3.81 + 2.0 * std::sin(2 * std::numbers::pi * 5 * k / 1024.0) << "\n";
  }
  // Independent points, so that only Step 3 can make them correlated.
  const std::string base =
      "--preset case1 --coherence none --points 2 --samples 2048 --dt 0.5 --out ";
  ASSERT_EQ(synth("--lowcut 0.03 --measured " + measured + " " + base + dir.file("s.csv")), 0);
  ASSERT_EQ(synth(base + dir.file("n.csv")), 0);
  const Csv shared = read_csv(dir.file("s.csv")), alone = read_csv(dir.file("n.csv"));
  // The swell dominates both points with Step 3, and is absent without it.
  EXPECT_GT(correlation(shared.column("u0"), shared.column("u1")), 0.7);
  EXPECT_LT(std::fabs(correlation(alone.column("u0"), alone.column("u1"))), 0.3);
}

TEST(CliSynth, BadArgumentsExitWithUsageCode) {
  TempDir dir;
  const std::string out = " --out " + dir.file("x.csv");
  EXPECT_EQ(synth("--points 2" + out), 2);  // neither --preset nor --params
  EXPECT_EQ(synth("--preset case1 --params 1,2,3,4,5" + out), 2);
  EXPECT_EQ(synth("--preset case9" + out), 2);
  EXPECT_EQ(synth("--preset case1 --samples 1023" + out), 2);
  EXPECT_EQ(synth("--preset case1 --points 0" + out), 2);
  EXPECT_EQ(synth("--preset case1 --dt 0" + out), 2);
  EXPECT_EQ(synth("--params 1,2,3 --mean 3 --sigma 1 --height 3 --roughness 0.3" + out), 2);
  EXPECT_EQ(synth("--params 83762,20941,1.78,1.57,2.1 --mean 3" + out), 2);
  EXPECT_EQ(synth("--preset case1 --lowcut 0.02" + out), 2);
  EXPECT_EQ(synth("--preset case1 --lowcut 0.02 --measured " + dir.file("none.csv") + out), 2);
  EXPECT_EQ(synth("--preset case1"), 2);  // --out is required
  EXPECT_EQ(synth("--preset case1 --coherence vonkarman" + out), 2);
  EXPECT_EQ(synth("--preset case1 --decay -1,2" + out), 2);
  EXPECT_EQ(synth("--preset case1 --decay nan,2" + out), 2);
  EXPECT_EQ(synth("--preset case1 --decay 10" + out), 2);
  EXPECT_EQ(synth("--preset case1 --coherence iec --decay 10,6" + out), 2);
  EXPECT_EQ(synth("--preset case1 --lateral torus" + out), 2);
  EXPECT_EQ(synth("--preset case1 --spacing 0" + out), 2);
  EXPECT_FALSE(std::filesystem::exists(dir.file("x.csv")));
  // An unwritable output is a runtime failure, not a usage error.
  EXPECT_EQ(synth("--preset case1 --out " + dir.file("no/such/dir.csv")), 1);
}

// stderr of `windlog synth ARGS` (stdout discarded), and its exit status.
int synth_stderr(const std::string& args, const TempDir& dir, std::string& err) {
  const std::string path = dir.file("stderr.txt");
  const std::string cmd = kWindlog + " synth " + args + " 2>" + path + " >/dev/null";
  const int status = std::system(cmd.c_str());
  std::ifstream in(path);
  err.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// The plumbing of --coherence (its statistics are tested in wind/): on by default, so
// neighbouring points 0.5 m apart share their gusts; none makes them independent again.
TEST(CliSynth, CoherenceIsOnByDefaultAndNoneMakesPointsIndependent) {
  TempDir dir;
  const std::string base = "--preset case1 --points 4 --samples 2048 --dt 0.5 --spacing 0.5 ";
  std::string err;
  ASSERT_EQ(synth_stderr(base + "--out " + dir.file("d.csv"), dir, err), 0);
  EXPECT_NE(err.find("coherence davenport (C_u 10, C_v 6.5)"), std::string::npos) << err;
  EXPECT_NE(err.find("clipped eigenvalues u 0 v 0"), std::string::npos) << err;
  ASSERT_EQ(synth(base + "--coherence none --out " + dir.file("n.csv")), 0);
  ASSERT_EQ(synth(base + "--coherence iec --lateral periodic --out " + dir.file("i.csv")), 0);
  ASSERT_EQ(synth(base + "--decay 16,16 --out " + dir.file("s.csv")), 0);
  const Csv coherent = read_csv(dir.file("d.csv")), none = read_csv(dir.file("n.csv"));
  const Csv iec = read_csv(dir.file("i.csv")), steep = read_csv(dir.file("s.csv"));
  EXPECT_GT(correlation(coherent.column("u0"), coherent.column("u1")), 0.5);
  EXPECT_GT(correlation(coherent.column("v0"), coherent.column("v1")), 0.3);
  EXPECT_GT(correlation(iec.column("u0"), iec.column("u1")), 0.5);
  EXPECT_LT(std::fabs(correlation(none.column("u0"), none.column("u1"))), 0.3);
  // A steeper decay: less coherent at the same spacing.
  EXPECT_LT(correlation(steep.column("u0"), steep.column("u1")),
            correlation(coherent.column("u0"), coherent.column("u1")));
}

TEST(CliSynth, ASpacingTooCoarseForCoherenceIsWarnedAbout) {
  TempDir dir;
  std::string err;
  ASSERT_EQ(synth_stderr("--preset case1 --points 3 --samples 256 --dt 0.1 --spacing 200 --out " +
                             dir.file("c.csv"),
                         dir, err),
            0);
  EXPECT_NE(err.find("too coarse"), std::string::npos) << err;
  ASSERT_EQ(synth_stderr("--preset case1 --points 3 --samples 256 --dt 0.1 --spacing 0.5 --out " +
                             dir.file("f.csv"),
                         dir, err),
            0);
  EXPECT_EQ(err.find("too coarse"), std::string::npos) << err;
}

}  // namespace
