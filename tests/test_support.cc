// Copyright 2026 The hevsize Authors.
#include "tests/test_support.h"

#include "engine/common/check.h"
#include "engine/powertrain/design_variables.h"
#include "engine/powertrain/model_parameters.h"

#include <fstream>
#include <sys/stat.h>
#include <sys/wait.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>

namespace hevsize::testing {
namespace {
bool Exists(const std::string& p) {
  struct stat st;
  return stat(p.c_str(), &st) == 0;
}
}  // namespace

std::string SharedDir() {
  const char* env = std::getenv("HEVSIZE_SHARED_DIR");
  std::string dir = env != nullptr ? env : HEVSIZE_SHARED_DIR;
  return Exists(dir) ? dir : std::string();
}

std::string SharedFile(const std::string& relative_path) {
  const std::string dir = SharedDir();
  if (dir.empty()) return {};
  const std::string path = dir + "/" + relative_path;
  return Exists(path) ? path : std::string();
}

std::string EngineBinary() { return HEVSIZE_ENGINE_BIN; }

int RunCommand(const std::string& command, std::string* output, bool merge_stderr) {
  const std::string full = merge_stderr ? command + " 2>&1" : command;
  FILE* pipe = popen(full.c_str(), "r");
  if (pipe == nullptr) return -1;
  std::array<char, 4096> buffer;
  output->clear();
  size_t n;
  while ((n = fread(buffer.data(), 1, buffer.size(), pipe)) > 0) output->append(buffer.data(), n);
  const int status = pclose(pipe);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string MakeTempDir() {
  char tmpl[] = "/tmp/hevsize_test_XXXXXX";
  const char* dir = mkdtemp(tmpl);
  return dir != nullptr ? dir : std::string();
}

std::string WriteFile(const std::string& dir, const std::string& name, const std::string& text) {
  const std::string path = dir + "/" + name;
  std::ofstream out(path);
  out << text;
  out.close();
  if (!out) ADD_FAILURE() << "cannot write " << path;
  return path;
}

std::string WriteTempFile(const std::string& name, const std::string& text) {
  return WriteFile(MakeTempDir(), name, text);
}

int CountSubstring(const std::string& text, const std::string& needle) {
  if (needle.empty()) return 0;
  int n = 0;
  for (std::size_t at = text.find(needle); at != std::string::npos; at = text.find(needle, at + needle.size())) ++n;
  return n;
}

std::string XmlWellFormedError(const std::vector<std::string>& paths) {
  std::string out;
  if (RunCommand("python3 -c 'import xml.dom.minidom' 2>/dev/null", &out) != 0) return "python3 is absent";
  std::string command =
      "python3 -c 'import sys, xml.dom.minidom\n"
      "for f in sys.argv[1:]:\n"
      "  try: xml.dom.minidom.parse(f)\n"
      "  except Exception as e: print(f, e); sys.exit(1)'";
  for (const std::string& p : paths) command += " '" + p + "'";
  if (RunCommand(command, &out, true) != 0) return out.empty() ? "python3 failed" : out;
  return "";
}

Json RunEngineJson(const std::string& args, int expected_exit) {
  std::string out;
  const int rc = RunCommand(EngineBinary() + " " + args, &out);
  EXPECT_EQ(rc, expected_exit) << args << "\n" << out;
  StatusOr<Json> j = ParseJson(out, "stdout");
  EXPECT_TRUE(j.ok()) << args << ": " << j.status().ToString() << "\n" << out;
  return j.ok() ? *j : Json();
}

void ExpectEngineBadInput(const std::string& args, const std::string& problem) {
  std::string err;
  // RunCommand appends "2>&1"; the subshell keeps stdout at /dev/null and sends stderr to us.
  const int rc = RunCommand("(" + EngineBinary() + " " + args + " >/dev/null)", &err, /*merge_stderr=*/true);
  EXPECT_EQ(rc, 2) << args << "\n" << err;
  ASSERT_FALSE(err.empty()) << args;
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << args << "\n" << err;
  EXPECT_EQ(err.back(), '\n') << args << "\n" << err;
  EXPECT_THAT(err, ::testing::StartsWith("hevsize-engine: ")) << args;
  EXPECT_THAT(err, ::testing::HasSubstr(problem)) << args;
}

engine::Powertrain BaselinePowertrain() { return BaselinePowertrain(engine::PaperModel()); }

engine::Powertrain BaselinePowertrain(const engine::ModelParameters& model) {
  StatusOr<engine::Powertrain> pt = engine::Powertrain::Create(model, engine::BaselineDesign());
  HEVSIZE_CHECK(pt.ok()) << pt.status().ToString();
  return *std::move(pt);
}

engine::DriveCycle StopAndGoCycle() {
  std::vector<double> v;
  for (int k = 0; k <= 20; ++k) v.push_back(0.5 * k);
  for (int k = 0; k < 30; ++k) v.push_back(10);
  for (int k = 1; k <= 10; ++k) v.push_back(10 - k);
  for (int k = 0; k < 4; ++k) v.push_back(0);
  return FlatCycle(v, "short");
}

engine::DriveCycle TwoGearCycle() {
  std::vector<double> v;
  for (int k = 0; k < 40; ++k) v.push_back(12);
  for (int k = 1; k <= 20; ++k) v.push_back(12 + 8.0 * k / 20);
  for (int k = 0; k < 40; ++k) v.push_back(20);
  return FlatCycle(v, "two-gear");
}

engine::DriveCycle FlatCycle(const std::vector<double>& speed_mps, const std::string& name) {
  engine::DriveCycle c;
  c.name = name;
  c.source = "test";
  c.time_step_s = 1.0;
  for (size_t k = 0; k < speed_mps.size(); ++k) {
    c.time_s.push_back(static_cast<double>(k));
    c.speed_mps.push_back(speed_mps[k]);
    c.grade.push_back(0.0);
  }
  HEVSIZE_CHECK(engine::ValidateCycleSamples(c).ok()) << engine::ValidateCycleSamples(c).ToString();
  return c;
}

engine::StudySpec CustomStudySpec() {
  using engine::DpBoundaryMethod;
  using engine::StudyOptimizer;
  constexpr std::uint64_t kTwoPow53 = std::uint64_t{1} << 53;
  const auto Var = [](const char* name) {
    const int i = engine::DesignVariableIndex(name);
    HEVSIZE_CHECK(i >= 0);
    return i;
  };
  engine::StudySpec s;
  s.name = "custom \"quoted\"\n\tname / \xc3\xbc";
  s.cycles = {{"builtin", 0.1 + 0.2}, {"/data/cycles/c-wtvc.csv", 1e-300}};
  // Fixed: lower/upper are not checked against the model bounds, only finite.
  s.variables[Var("mot_tor")] = {false, 0.1 + 0.2, 123.456, 1.63};
  s.variables[Var("sscale")] = {false, -0.0, 0, 1.2};  // value at the model upper bound
  s.variables[Var("motorp")] = {false, 0.5, 1.5, 0.883};
  // Free, a sliver-wide range and odd bounds.
  s.variables[Var("bat_ah")] = {true, 0.5, std::nextafter(0.5, 1.0), 1e-300};
  s.variables[Var("i0")] = {true, 2.0000000000000004, 7.999999999999999, 4.769};
  s.variables[Var("bat_num")] = {true, 0.5 + 1.0 / 3, 1 + 2.0 / 3, -5};
  s.doh_max = 0.1 + 0.2;
  s.top_speed_min_mph = -0.0;
  s.accel_time_max_s = 1000;
  s.grade_min_percent = -100;
  s.doe_size = 10000;
  s.seed = kTwoPow53;
  s.lhs.iterations = 0;
  s.lhs.phi_p = 200;
  s.optimizer = StudyOptimizer::kBobyqa;
  s.max_iterations = 10000;
  s.max_evaluations = 100000;
  s.xtol = 1e-300;
  s.ftol = 5e-324;  // the smallest subnormal
  s.fd_step = 0.25;
  s.central_differences = false;
  s.penalty = 999999.9999999999;
  s.dp.soc_step = 0.1 / 3;
  s.dp.torque_controls = 1001;
  s.dp.shift_penalty_g = 1000;
  s.dp.threads = 256;
  s.dp.boundary = DpBoundaryMethod::kNaive;
  return s;
}

}  // namespace hevsize::testing
