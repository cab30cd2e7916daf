// The scan file reader and the berth_detect CLI (good file, bad files: exit 2, field named).
#include "berth/perception/scan_json.hpp"

#include "synthetic.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <sys/wait.h>
#include <unistd.h>

namespace berth::perception {
namespace {

TEST(ScanJson, ParsesNumbersAndNulls) {
  const auto d = parseScanJson(
      R"({"angle_min": -3.14, "angle_increment": 0.5e-2, "range_max": 50, "stamp": {"sec": 1}, "ranges": [1.5, null, 2]})",
      "x.json");
  EXPECT_DOUBLE_EQ(d.angle_min, -3.14);
  EXPECT_DOUBLE_EQ(d.angle_increment, 0.005);
  ASSERT_EQ(d.ranges.size(), 3u);
  EXPECT_FLOAT_EQ(d.ranges[0], 1.5f);
  EXPECT_TRUE(std::isinf(d.ranges[1]));
  EXPECT_EQ(d.view().count, 3u);
}

std::string errorOf(const std::string& text) {
  try {
    parseScanJson(text, "bad.json");
  } catch (const ScanFileError& e) {
    return e.what();
  }
  return "";
}

TEST(ScanJson, ErrorsNameTheFileFieldAndExpectation) {
  EXPECT_NE(errorOf(R"({"angle_min": 0, "ranges": []})").find("'angle_increment'"), std::string::npos);
  const std::string e1 = errorOf(R"({"angle_min": 0, "angle_increment": 0.1, "ranges": [1, "x"]})");
  EXPECT_NE(e1.find("bad.json"), std::string::npos);
  EXPECT_NE(e1.find("'ranges'[1]"), std::string::npos);
  EXPECT_NE(e1.find("expected a number"), std::string::npos);
  EXPECT_NE(errorOf(R"({"angle_min": "a", "angle_increment": 0.1, "ranges": []})").find("'angle_min'"), std::string::npos);
  EXPECT_NE(errorOf(R"({"angle_min": 0, "angle_increment": 0.1, "ranges": 5})").find("'ranges'"), std::string::npos);
  EXPECT_NE(errorOf(R"({"angle_min": 0, "angle_increment": 0, "ranges": []})").find("field angle_increment 0: expected"),
            std::string::npos);
  // Angles the detector cannot index rays with (a fuzz finding) are refused at the file.
  EXPECT_NE(errorOf(R"({"angle_min": 0, "angle_increment": 1e-300, "ranges": []})").find("field angle_increment"),
            std::string::npos);
  EXPECT_NE(errorOf(R"({"angle_min": 1e300, "angle_increment": 0.1, "ranges": []})").find("field angle_min"),
            std::string::npos);
  EXPECT_NE(errorOf(R"({"angle_min": 0,)").find("malformed JSON"), std::string::npos);
  EXPECT_NE(errorOf("[1, 2]").find("expected a JSON object"), std::string::npos);
  EXPECT_NE(errorOf("").find("malformed JSON"), std::string::npos);
  EXPECT_NE(errorOf(R"({"angle_min": 0, "angle_increment": 0.1, "ranges": [1]} x)").find("after the JSON value"),
            std::string::npos);
  EXPECT_THROW(readScanJson("/nonexistent/scan.json"), ScanFileError);
}

struct CliRun {
  int code;
  std::string out, err;
};

CliRun runDetect(const std::string& args) {
  const auto dir = std::filesystem::temp_directory_path();
  const auto out = dir / ("berth_detect_out_" + std::to_string(::getpid()));
  const auto err = dir / ("berth_detect_err_" + std::to_string(::getpid()));
  const std::string cmd = std::string(BERTH_DETECT_EXE) + " " + args + " >" + out.string() + " 2>" + err.string();
  const int st = std::system(cmd.c_str());
  auto slurp = [](const std::filesystem::path& p) {
    std::ifstream in(p);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  };
  CliRun r{WIFEXITED(st) ? WEXITSTATUS(st) : -1, slurp(out), slurp(err)};
  std::filesystem::remove(out);
  std::filesystem::remove(err);
  return r;
}

std::string writeFile(const std::string& name, const std::string& text) {
  const auto p = std::filesystem::temp_directory_path() / (std::to_string(::getpid()) + "_" + name);
  std::ofstream(p) << text;
  return p.string();
}

std::string goodScanFile() {
  const DockTemplate tpl;
  const auto scan = test::castScan(test::dockBoxes(tpl, {10.0, -5.0, 0.0}), {6.0, -5.0, 0.0}, 0.1, 1);
  std::ostringstream o;
  o.precision(9);
  o << "{\"angle_min\": " << scan.angle_min << ", \"angle_increment\": " << scan.angle_increment
    << ", \"range_max\": 50.0, \"ranges\": [";
  for (std::size_t i = 0; i < scan.ranges.size(); ++i) {
    o << (i ? ", " : "");
    if (std::isfinite(scan.ranges[i])) {
      o << scan.ranges[i];
    } else {
      o << "null";
    }
  }
  o << "]}";
  return writeFile("good_scan.json", o.str());
}

TEST(BerthDetectCli, GoodFileWorldAndVesselFrame) {
  const std::string f = goodScanFile();
  CliRun r = runDetect("--scan " + f + " --pose 6,-5,0");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("\"detected\": true"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\"center\": [10"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\"time_ms\""), std::string::npos);
  EXPECT_NE(r.out.find("\"frame\": \"world\""), std::string::npos);
  r = runDetect("--scan " + f);
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("\"center\": [4"), std::string::npos) << r.out;  // dock 4 m ahead in the vessel frame
  r = runDetect("--scan " + f + " --param detector.max_range=3");  // the dock is out of range
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("\"detected\": false"), std::string::npos) << r.out;
  std::filesystem::remove(f);
}

TEST(BerthDetectCli, BadInputExitsTwoAndNamesTheField) {
  const std::string bad = writeFile("bad_scan.json", R"({"angle_min": 0, "angle_increment": 0.1, "ranges": [1, true]})");
  CliRun r = runDetect("--scan " + bad);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("'ranges'[1]"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(bad), std::string::npos) << r.err;
  const std::string missing = writeFile("missing.json", R"({"angle_min": 0, "ranges": [1]})");
  r = runDetect("--scan " + missing);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("'angle_increment'"), std::string::npos) << r.err;
  const std::string trunc = writeFile("trunc.json", R"({"angle_min": 0, "angle_incr)");
  r = runDetect("--scan " + trunc);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("malformed JSON"), std::string::npos) << r.err;
  EXPECT_EQ(runDetect("--scan /nonexistent.json").code, 2);
  EXPECT_EQ(runDetect("").code, 2);                                      // --scan missing
  EXPECT_EQ(runDetect("--scan " + bad + " --pose 1,2").code, 2);         // pose needs 3 numbers
  EXPECT_EQ(runDetect("--scan " + bad + " --bogus").code, 2);            // unknown flag
  r = runDetect("--scan " + bad + " --param detector.nope=1");  // unknown parameter
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("detector.nope"), std::string::npos) << r.err;
  std::filesystem::remove(bad);
  std::filesystem::remove(missing);
  std::filesystem::remove(trunc);
}

}  // namespace
}  // namespace berth::perception
