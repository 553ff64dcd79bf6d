// The limbnav executable as a user meets it: help text, exit codes, and one
// clear error line naming the field for bad scenario files, with nothing
// left in --out.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <map>
#include <regex>
#include <set>
#include <string>
#include <vector>

#include "limbnav/util/file.h"

namespace limbnav {
namespace {

struct CommandResult {
  int exit_code = -1;
  std::string out;  // stdout and stderr together
};

CommandResult RunLimbnav(const std::string& args) {
  const std::string command =
      std::string(LIMBNAV_BINARY) + " " + args + " 2>&1";
  CommandResult result;
  FILE* pipe = ::popen(command.c_str(), "r");
  char buffer[4096];
  while (std::fgets(buffer, sizeof(buffer), pipe)) result.out += buffer;
  const int status = ::pclose(pipe);
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return result;
}

std::filesystem::path TempDir() {
  static const auto dir = std::filesystem::temp_directory_path() /
                          ("limbnav_cli_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  return dir;
}

std::string DefaultScenarioText() {
  return ReadFileToString(std::string(LIMBNAV_SOURCE_DIR) +
                          "/datasets/scenarios/lumio_3day.yaml");
}

// Writes the default scenario with one edit, returns its path.
std::string EditedScenario(const std::string& name,
                           const std::string& pattern,
                           const std::string& replacement) {
  const std::string text =
      std::regex_replace(DefaultScenarioText(),
                         std::regex(pattern),
                         replacement,
                         std::regex_constants::format_first_only);
  EXPECT_NE(text, DefaultScenarioText()) << pattern;
  const auto path = TempDir() / (name + ".yaml");
  WriteFileAtomic(path, text);
  return path.string();
}

TEST(Cli, HelpListsCommandsAndFlags) {
  const CommandResult help = RunLimbnav("help");
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_NE(help.out.find("simulate"), std::string::npos);
  const CommandResult sim_help = RunLimbnav("simulate --help");
  EXPECT_EQ(sim_help.exit_code, 0);
  EXPECT_NE(sim_help.out.find("--scenario"), std::string::npos);
  EXPECT_NE(sim_help.out.find("--out"), std::string::npos);
}

TEST(Cli, HyphenatedFlagsAreAccepted) {
  const auto out = TempDir() / "hyphen";
  const CommandResult r = RunLimbnav(
      "simulate --norender --quiet --exposure-ms=20 --out " + out.string());
  EXPECT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(ReadFileToString(out / "scenario.yaml").find("exposure_ms: 20"),
            std::string::npos);
  EXPECT_NE(
      RunLimbnav("simulate --norender --exposure-ms=-3 --out " + out.string())
          .exit_code,
      0);
  std::filesystem::remove_all(out);
}

TEST(Cli, UnknownCommandAndFlagFail) {
  EXPECT_NE(RunLimbnav("simulat").exit_code, 0);
  EXPECT_NE(RunLimbnav("simulate --no_such_flag=1").exit_code, 0);
  EXPECT_NE(RunLimbnav("simulate").exit_code, 0);  // --out missing
}

TEST(Cli, BadScenarioGivesOneLineNamingTheFieldAndWritesNothing) {
  struct Case {
    std::string name, pattern, replacement, expected;
  };
  const std::vector<Case> cases = {
      {"missing_key", "step_s: 300\n", "", "step_s: missing"},
      {"wrong_type",
       "jacobi_constant: 3.09",
       "jacobi_constant: three",
       "orbit.jacobi_constant: expected a number"},
      {"negative_duration",
       "duration_s: 259200",
       "duration_s: -1",
       "duration_s: must be positive"},
      {"unknown_frame",
       "trajectory_frame: J2000",
       "trajectory_frame: ITRF93",
       "unknown frame 'ITRF93'"},
      // Above the L2 halo family's bifurcation from the planar Lyapunov
      // family (C ~ 3.15) there is no halo: the correction cannot converge.
      {"no_halo",
       "jacobi_constant: 3.09",
       "jacobi_constant: 3.19",
       "scenario orbit"},
  };
  for (const Case& c : cases) {
    const std::string scenario =
        EditedScenario(c.name, c.pattern, c.replacement);
    const auto out = TempDir() / ("out_" + c.name);
    const CommandResult r = RunLimbnav("simulate --scenario " + scenario +
                                       " --out " + out.string());
    EXPECT_EQ(r.exit_code, 2) << c.name << ": " << r.out;
    EXPECT_NE(r.out.find(c.expected), std::string::npos)
        << c.name << ": " << r.out;
    // One line, starting with the command.
    EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << r.out;
    EXPECT_EQ(r.out.rfind("limbnav simulate: error: ", 0), 0u) << r.out;
    EXPECT_FALSE(std::filesystem::exists(out)) << c.name;
  }
  // Missing data files: the DEM and the star catalogue (found only when
  // rendering starts, after the staging directory exists).
  const std::vector<Case> data_cases = {
      {"missing_dem", "dem_dir: moon", "dem_dir: no_such_moon", "no_such_moon"},
      {"missing_catalog",
       "catalog: stars/bsc5.dat",
       "catalog: stars/none.dat",
       "stars/none.dat"},
  };
  for (const Case& c : data_cases) {
    const std::string scenario =
        EditedScenario(c.name, c.pattern, c.replacement);
    const auto out = TempDir() / ("out_" + c.name);
    const CommandResult r =
        RunLimbnav("simulate --quiet --frames 0 --scenario " + scenario +
                   " --out " + out.string());
    EXPECT_EQ(r.exit_code, 2) << c.name << ": " << r.out;
    EXPECT_NE(r.out.find(c.expected), std::string::npos)
        << c.name << ": " << r.out;
    EXPECT_FALSE(std::filesystem::exists(out)) << c.name;
  }
  // Nothing staged is left beside the outputs either.
  for (const auto& entry : std::filesystem::directory_iterator(TempDir())) {
    EXPECT_EQ(entry.path().string().find(".tmp-"), std::string::npos)
        << entry.path();
  }
  std::filesystem::remove_all(TempDir());
}

}  // namespace
}  // namespace limbnav

namespace limbnav {
namespace {

TEST(Cli, LocateGivesJsonAndNamesTheBadLine) {
  const std::string src = LIMBNAV_SOURCE_DIR;
  const std::string camera =
      " --camera " + src + "/calibration/cameras/aastr_default.yaml";
  const CommandResult ok =
      RunLimbnav("locate --points " + src +
                 "/datasets/examples/limb_points_example.csv" + camera);
  EXPECT_EQ(ok.exit_code, 0) << ok.out;
  EXPECT_EQ(ok.out.rfind("{\"status\": \"ok\"", 0), 0u) << ok.out;
  const auto bad = std::filesystem::temp_directory_path() /
                   ("limbnav_cli_pts_" + std::to_string(::getpid()) + ".csv");
  WriteFileAtomic(bad, "u_px,v_px\n1,2\n3,abc\n");
  const CommandResult r =
      RunLimbnav("locate --points " + bad.string() + camera);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.out.find(":3:"), std::string::npos) << r.out;
  WriteFileAtomic(bad, "u_px,v_px\n1,2\nnan,4\n");
  EXPECT_EQ(RunLimbnav("locate --points " + bad.string() + camera).exit_code,
            2);
  std::filesystem::remove(bad);
}

}  // namespace
}  // namespace limbnav

namespace limbnav {
namespace {

// `limbnav montecarlo` before `limbnav process`: one line naming the
// missing limb_points directory and the stage to run; bad run counts and
// unknown error sources are refused before anything is read.
TEST(Cli, MonteCarloNeedsTheProcessStageAndValidRuns) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("limbnav_cli_mc_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const CommandResult missing = RunLimbnav(
      "montecarlo --quiet --dataset " + dir.string() + " --images overexposed");
  EXPECT_EQ(missing.exit_code, 2) << missing.out;
  EXPECT_NE(
      missing.out.find(
          (dir / "results" / "overexposed-default" / "limb_points").string()),
      std::string::npos)
      << missing.out;
  EXPECT_NE(missing.out.find("limbnav process"), std::string::npos)
      << missing.out;
  EXPECT_EQ(std::count(missing.out.begin(), missing.out.end(), '\n'), 1)
      << missing.out;
  EXPECT_EQ(missing.out.rfind("limbnav montecarlo: error: ", 0), 0u)
      << missing.out;

  const CommandResult zero =
      RunLimbnav("montecarlo --runs 0 --dataset " + dir.string());
  EXPECT_EQ(zero.exit_code, 2) << zero.out;
  EXPECT_NE(zero.out.find("--runs"), std::string::npos) << zero.out;

  const CommandResult unknown =
      RunLimbnav("montecarlo --sources_off attitude,stray_light --dataset " +
                 dir.string());
  EXPECT_EQ(unknown.exit_code, 2) << unknown.out;
  EXPECT_NE(unknown.out.find("stray_light"), std::string::npos) << unknown.out;
  EXPECT_FALSE(std::filesystem::exists(dir / "results")) << dir;
  std::filesystem::remove_all(dir);
}

TEST(Cli, FilterTuningFlagsAreChecked) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("limbnav_cli_tune_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  struct Case {
    std::string flags, named;
  };
  for (const Case& c :
       {Case{"--bias_sigma_km 30,30", "--bias_sigma_km"},
        Case{"--bias_sigma_km 30,x,30", "'x'"},
        Case{"--bias_sigma_km 30,-1,30", "--bias_sigma_km"},
        Case{"--bias_tau_h 0", "--bias_tau_h"},
        Case{"--acc_tau_h nan", "--acc_tau_h"},
        Case{"--consider_radius_bias_px nan", "--consider_radius_bias_px"}}) {
    for (const char* command : {"filter", "montecarlo"}) {
      const CommandResult r =
          RunLimbnav(std::string(command) + " --quiet " + c.flags +
                     " --dataset " + dir.string());
      EXPECT_EQ(r.exit_code, 2) << command << " " << c.flags << ": " << r.out;
      EXPECT_NE(r.out.find(c.named), std::string::npos)
          << command << " " << c.flags << ": " << r.out;
      EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << r.out;
    }
  }
  EXPECT_FALSE(std::filesystem::exists(dir / "results")) << dir;
  std::filesystem::remove_all(dir);
}

// The calibration file is the chain's whole knowledge of its sensor: a
// missing one, one whose camera is not the images' detector, or one with a
// non-physical value, is refused with one line naming it (exit 2), and no
// results are written.
TEST(Cli, BadCalibrationFilesAreRefused) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("limbnav_cli_calibration_" + std::to_string(::getpid()));
  ASSERT_EQ(RunLimbnav("simulate --quiet --frames 864 --out " + dir.string())
                .exit_code,
            0);
  const std::string good = ReadFileToString(dir / "calibration.yaml");
  struct Case {
    std::string name, pattern, replacement, named;
  };
  for (const Case& c :
       {Case{"small",
             "width_px: 1024\n  height_px: 1024",
             "width_px: 512\n  height_px: 512",
             "512 x 512 px"},
        Case{"psf",
             "psf_sigma_px: [0-9.e+-]+",
             "psf_sigma_px: -1",
             "optics.psf_sigma_px: must be positive"},
        Case{"bits",
             "bits: 12",
             "bits: 7",
             "str.threshold_dn: 200 is not below the saturation 127 DN"},
        Case{"typo",
             "  shape: lola_dem",
             "  shape: lola_dem\n  shap: x",
             "moon.shap"}}) {
    const std::string text =
        std::regex_replace(good,
                           std::regex(c.pattern),
                           c.replacement,
                           std::regex_constants::format_first_only);
    ASSERT_NE(text, good) << c.name;
    const auto path = dir / (c.name + ".yaml");
    WriteFileAtomic(path, text);
    const CommandResult r = RunLimbnav(
        "process --quiet --dataset " + dir.string() + " --calibration " +
        path.string() + " --out " + (dir / ("out_" + c.name)).string());
    EXPECT_EQ(r.exit_code, 2) << c.name << ": " << r.out;
    EXPECT_NE(r.out.find(c.named), std::string::npos)
        << c.name << ": " << r.out;
    EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << r.out;
    EXPECT_FALSE(std::filesystem::exists(dir / ("out_" + c.name)));
  }
  std::filesystem::remove(dir / "calibration.yaml");
  const CommandResult missing =
      RunLimbnav("process --quiet --dataset " + dir.string());
  EXPECT_EQ(missing.exit_code, 2) << missing.out;
  EXPECT_NE(missing.out.find((dir / "calibration.yaml").string()),
            std::string::npos)
      << missing.out;
  std::filesystem::remove_all(dir);
}

// From another working directory, with an image folder of any name and no
// truth: the data files (shape map) are found where the project is.
TEST(Cli, RecordedImagesRunFromAnyDirectory) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("limbnav_cli_recorded_" + std::to_string(::getpid()));
  ASSERT_EQ(RunLimbnav("simulate --quiet --frames 0,1 --out " + dir.string())
                .exit_code,
            0);
  std::filesystem::rename(dir / "images" / "nominal", dir / "images" / "cam_a");
  std::filesystem::remove(dir / "scenario.yaml");
  const std::string command = "cd / && " + std::string(LIMBNAV_BINARY) +
                              " process --quiet --dataset " + dir.string() +
                              " --images cam_a --pipeline nominal 2>&1";
  FILE* pipe = ::popen(command.c_str(), "r");
  std::string out;
  char buffer[4096];
  while (std::fgets(buffer, sizeof(buffer), pipe)) out += buffer;
  EXPECT_EQ(::pclose(pipe), 0) << out;
  EXPECT_NE(out.find("2 of 2 frames ok"), std::string::npos) << out;
  EXPECT_TRUE(std::filesystem::exists(dir / "results" / "cam_a-default" /
                                      "measurements.csv"));
  // A set whose name says nothing needs its pipeline.
  const CommandResult r = RunLimbnav("process --quiet --dataset " +
                                     dir.string() + " --images cam_a");
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("give the pipeline"), std::string::npos) << r.out;
  std::filesystem::remove_all(dir);
}

// The recorded sequence shipped in datasets/examples/recorded
// (docs/recorded-data.md): STR outputs and knowledge only, no truth. It runs
// through process and filter from another working directory, and nothing is
// written into the example.
TEST(Cli, RecordedExampleRunsThroughProcessAndFilter) {
  const std::string example =
      std::string(LIMBNAV_SOURCE_DIR) + "/datasets/examples/recorded";
  ASSERT_TRUE(std::filesystem::exists(example + "/frames.csv"));
  ASSERT_FALSE(std::filesystem::exists(example + "/scenario.yaml"));
  const auto out = TempDir() / "recorded";
  const std::string process =
      "cd / && " + std::string(LIMBNAV_BINARY) + " process --quiet --dataset " +
      example + " --images seq --pipeline nominal --segments " + example +
      "/str --windows " + example + "/str --out " + out.string() + " 2>&1";
  FILE* pipe = ::popen(process.c_str(), "r");
  std::string text;
  char buffer[4096];
  while (std::fgets(buffer, sizeof(buffer), pipe)) text += buffer;
  ASSERT_EQ(::pclose(pipe), 0) << text;
  EXPECT_NE(text.find("12 of 12 frames ok"), std::string::npos) << text;
  const CommandResult filter = RunLimbnav(
      "filter --dataset " + example + " --images seq --pipeline nominal " +
      "--measurements " + (out / "measurements.csv").string() + " --out " +
      out.string());
  EXPECT_EQ(filter.exit_code, 0) << filter.out;
  EXPECT_NE(filter.out.find("11 updates, 0 gated"), std::string::npos)
      << filter.out;
  // No truth, so no position error is reported.
  EXPECT_EQ(filter.out.find("position error"), std::string::npos) << filter.out;
  const CommandResult images = RunLimbnav(
      "process --quiet --dataset " + example +
      " --images cam_a --pipeline nominal --out " + (out / "cam_a").string());
  EXPECT_EQ(images.exit_code, 0) << images.out;
  EXPECT_NE(images.out.find("2 of 2 frames ok"), std::string::npos)
      << images.out;
  EXPECT_FALSE(std::filesystem::exists(example + "/results"));
}

}  // namespace
}  // namespace limbnav

namespace limbnav {
namespace {

int CountNewlines(const std::string& s) {
  return static_cast<int>(std::count(s.begin(), s.end(), '\n'));
}

// limbnav batch refuses bad input with one line naming what is wrong, exit
// 2, and writes nothing.
TEST(Cli, BatchRefusesBadInputWithOneLine) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("limbnav_cli_batch_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string recorded =
      std::string(LIMBNAV_SOURCE_DIR) + "/datasets/examples/recorded";
  std::filesystem::copy_file(recorded + "/frames.csv", dir / "frames.csv");
  std::filesystem::copy_file(recorded + "/calibration.yaml",
                             dir / "calibration.yaml");

  const CommandResult no_dataset = RunLimbnav("batch");
  EXPECT_EQ(no_dataset.exit_code, 2) << no_dataset.out;
  EXPECT_NE(no_dataset.out.find("--dataset"), std::string::npos)
      << no_dataset.out;

  const CommandResult no_points =
      RunLimbnav("batch --quiet --dataset " + dir.string());
  EXPECT_EQ(no_points.exit_code, 2) << no_points.out;
  EXPECT_NE(no_points.out.find(
                (dir / "results" / "nominal-default" / "limb_points").string()),
            std::string::npos)
      << no_points.out;
  EXPECT_EQ(std::count(no_points.out.begin(), no_points.out.end(), '\n'), 1)
      << no_points.out;

  const CommandResult bad_mode = RunLimbnav(
      "batch --batch_params focal=sometimes --dataset " + dir.string());
  EXPECT_EQ(bad_mode.exit_code, 2) << bad_mode.out;
  EXPECT_NE(bad_mode.out.find("sometimes"), std::string::npos) << bad_mode.out;

  const CommandResult bad_group =
      RunLimbnav("calibrate --estimate focal,bogus --dataset " + dir.string());
  EXPECT_EQ(bad_group.exit_code, 2) << bad_group.out;
  EXPECT_NE(bad_group.out.find("bogus"), std::string::npos) << bad_group.out;

  // The limb-model options need what they apply: a Sun offset in the
  // calibration file, the chain's estimates in measurements.csv.
  const auto points = dir / "results" / "nominal-default" / "limb_points";
  std::filesystem::create_directories(points);
  WriteFileAtomic(points / "0000.csv", "u_px,v_px,sigma_px\n1,2,0.1\n");
  const CommandResult no_sun_offset =
      RunLimbnav("batch --quiet --sun_offset --dataset " + dir.string());
  EXPECT_EQ(no_sun_offset.exit_code, 2) << no_sun_offset.out;
  EXPECT_NE(no_sun_offset.out.find("limb.sun_offset_px 0"), std::string::npos)
      << no_sun_offset.out;
  EXPECT_EQ(CountNewlines(no_sun_offset.out), 1) << no_sun_offset.out;
  const CommandResult no_estimates =
      RunLimbnav("batch --quiet --terrain_points --dataset " + dir.string());
  EXPECT_EQ(no_estimates.exit_code, 2) << no_estimates.out;
  EXPECT_NE(no_estimates.out.find("--terrain_points: "), std::string::npos)
      << no_estimates.out;
  EXPECT_NE(no_estimates.out.find("measurements.csv does not exist"),
            std::string::npos)
      << no_estimates.out;
  std::filesystem::remove(points / "0000.csv");

  // Limb points of a frame frames.csv does not have.
  WriteFileAtomic(points / "9999.csv", "u_px,v_px,sigma_px\n1,2,0.1\n");
  const CommandResult unknown =
      RunLimbnav("batch --quiet --dataset " + dir.string());
  EXPECT_EQ(unknown.exit_code, 2) << unknown.out;
  EXPECT_NE(unknown.out.find("9999.csv"), std::string::npos) << unknown.out;
  EXPECT_FALSE(
      std::filesystem::exists(dir / "results" / "nominal-default" / "batch"));
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace limbnav

// Issue 14: strict command lines, exit codes, no replaced datasets.
namespace limbnav {
namespace {

int CountLines(const std::string& s) {
  return static_cast<int>(std::count(s.begin(), s.end(), '\n'));
}

// The flag names `limbnav help <command>` lists ("  --name (type; ...").
std::vector<std::string> HelpFlags(const std::string& command) {
  const CommandResult help = RunLimbnav("help " + command);
  EXPECT_EQ(help.exit_code, 0) << command;
  std::vector<std::string> flags;
  const std::regex line("\n  --([a-z0-9_]+) \\(");
  for (std::sregex_iterator it(help.out.begin(), help.out.end(), line), end;
       it != end;
       ++it) {
    flags.push_back((*it)[1]);
  }
  return flags;
}

const std::vector<std::string>& CommandNames() {
  static const std::vector<std::string> names = {"simulate",
                                                 "design-arc",
                                                 "process",
                                                 "filter",
                                                 "montecarlo",
                                                 "batch",
                                                 "calibrate",
                                                 "locate",
                                                 "run"};
  return names;
}

// Every flag that some command has and another does not is refused by the
// other with one line naming the flag and the command, exit 2, before
// anything runs (gflags alone accepted every command's flags everywhere).
TEST(CliStrict, EachCommandRefusesTheFlagsOfOthers) {
  std::map<std::string, std::set<std::string>> own;
  std::set<std::string> all;
  for (const std::string& c : CommandNames()) {
    const std::vector<std::string> flags = HelpFlags(c);
    EXPECT_FALSE(flags.empty()) << c;
    own[c].insert(flags.begin(), flags.end());
    all.insert(flags.begin(), flags.end());
  }
  // What the help shows is what the command reads (a sample of each kind).
  EXPECT_TRUE(own["simulate"].count("scenario") &&
              own["simulate"].count("out"));
  EXPECT_FALSE(own["simulate"].count("bias_sigma_km"));
  EXPECT_TRUE(own["filter"].count("bias_sigma_km"));
  EXPECT_TRUE(own["process"].count("calibration"));
  EXPECT_FALSE(own["process"].count("camera"));
  EXPECT_FALSE(own["design-arc"].count("out"));
  int refused = 0;
  for (const std::string& c : CommandNames()) {
    // A few foreign flags of each command (all of them would take minutes
    // of process start-ups): the first, the last and every thirteenth.
    std::vector<std::string> foreign;
    for (const std::string& f : all) {
      if (!own[c].count(f)) foreign.push_back(f);
    }
    for (std::size_t i = 0; i < foreign.size(); ++i) {
      if (i % 13 != 0 && i + 1 != foreign.size()) continue;
      const CommandResult r = RunLimbnav(c + " --" + foreign[i] + "=1");
      EXPECT_EQ(r.exit_code, 2) << c << " --" << foreign[i] << ": " << r.out;
      EXPECT_EQ(r.out,
                "limbnav " + c + ": unknown flag --" + foreign[i] +
                    " for this command (see limbnav help " + c + ")\n");
      ++refused;
    }
  }
  EXPECT_GT(refused, 20);
  // The spelling is the user's: hyphens, a single dash, --no for booleans.
  EXPECT_EQ(RunLimbnav("simulate --bias-tau-h 3").out,
            "limbnav simulate: unknown flag --bias-tau-h for this command "
            "(see limbnav help simulate)\n");
  EXPECT_EQ(RunLimbnav("locate -runs=3").exit_code, 2);
  EXPECT_EQ(RunLimbnav("filter --noevaluate").exit_code, 2);
  // Flags that exist nowhere, and gflags' and glog's own.
  for (const char* flag : {"--no_such_flag=1",
                           "--flagfile=/dev/null",
                           "--v=2",
                           "--logtostderr",
                           "--fromenv=out"}) {
    const CommandResult r = RunLimbnav(std::string("simulate ") + flag);
    EXPECT_EQ(r.exit_code, 2) << flag << ": " << r.out;
    EXPECT_EQ(r.out.rfind("limbnav simulate: unknown flag --", 0), 0u)
        << flag << ": " << r.out;
    EXPECT_EQ(CountLines(r.out), 1) << r.out;
  }
}

// A bad value or a missing one: exit 2, one line that starts with the
// command (gflags printed an unprefixed "ERROR:" and exited 1).
TEST(CliStrict, BadFlagValuesGiveOnePrefixedLineAndExit2) {
  struct Case {
    std::string args, expected;
  };
  for (const Case& c :
       {Case{"montecarlo --runs abc",
             "limbnav montecarlo: --runs: 'abc' is not a valid int32 value"},
        Case{"simulate --threads=2.5",
             "limbnav simulate: --threads: '2.5' is not a valid int32"},
        Case{"simulate --render=maybe",
             "limbnav simulate: --render: 'maybe' is not a valid bool"},
        Case{"filter --edge_sigma_px one",
             "limbnav filter: --edge_sigma_px: 'one' is not a valid double"},
        Case{"simulate --knowledge_seed=-1",
             "limbnav simulate: --knowledge_seed: '-1' is not a valid uint64"},
        Case{"simulate --out", "limbnav simulate: --out: needs a value"}}) {
    const CommandResult r = RunLimbnav(c.args);
    EXPECT_EQ(r.exit_code, 2) << c.args << ": " << r.out;
    EXPECT_EQ(r.out.rfind(c.expected, 0), 0u) << c.args << ": " << r.out;
    EXPECT_EQ(CountLines(r.out), 1) << c.args << ": " << r.out;
    EXPECT_EQ(r.out.find("ERROR:"), std::string::npos) << r.out;
  }
  // No command is a usage error too; help is not.
  EXPECT_EQ(RunLimbnav("").exit_code, 2);
  EXPECT_EQ(RunLimbnav("help").exit_code, 0);
  EXPECT_EQ(RunLimbnav("help no-such-command").exit_code, 2);
}

// The help's table of exit statuses, and the documents it points to exist
// (it pointed to a DESIGN.md that is not in the repository).
TEST(CliStrict, HelpListsExitCodesAndExistingDocuments) {
  const CommandResult help = RunLimbnav("help");
  EXPECT_EQ(help.out.find("DESIGN.md"), std::string::npos) << help.out;
  for (const char* code :
       {"\n  0 ", "\n  1 ", "\n  2 ", "\n  3 ", "\n  130 "}) {
    EXPECT_NE(help.out.find(code), std::string::npos) << code;
  }
  const std::regex doc("docs/[a-z_-]+\\.md");
  int docs = 0;
  for (std::sregex_iterator it(help.out.begin(), help.out.end(), doc), end;
       it != end;
       ++it, ++docs) {
    EXPECT_TRUE(std::filesystem::exists(std::string(LIMBNAV_SOURCE_DIR) + "/" +
                                        it->str()))
        << it->str();
  }
  EXPECT_GE(docs, 2);
  // The same table is in the README.
  const std::string readme =
      ReadFileToString(std::string(LIMBNAV_SOURCE_DIR) + "/README.md");
  EXPECT_NE(readme.find("| 3 |"), std::string::npos);
  EXPECT_NE(readme.find("| 130 |"), std::string::npos);
}

// Every --solver spelling the help advertises passes the option check (the
// run then stops at the missing dataset, not at the solver); others do not.
TEST(CliStrict, ProcessAcceptsEverySolverTheHelpAdvertises) {
  const std::string help = RunLimbnav("help process").out;
  std::smatch m;
  ASSERT_TRUE(
      std::regex_search(help,
                        m,
                        std::regex("solver: ([a-z_]+), ([a-z_]+) or ([a-z_]+) "
                                   "\\(also written ([a-z_]+)\\)")))
      << help;
  const auto dir = TempDir() / "no_dataset";
  for (int i = 1; i <= 4; ++i) {
    const CommandResult r =
        RunLimbnav("process --quiet --solver " + m[i].str() + " --dataset " +
                   dir.string());
    EXPECT_EQ(r.exit_code, 2) << m[i] << ": " << r.out;
    EXPECT_EQ(r.out.find("solver"), std::string::npos) << m[i] << ": " << r.out;
    EXPECT_NE(r.out.find(dir.string()), std::string::npos) << r.out;
  }
  const CommandResult bad =
      RunLimbnav("process --solver svd --dataset " + dir.string());
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.out.find("solver must be tls, ols or bias_compensated"),
            std::string::npos)
      << bad.out;
}

// An existing dataset (and what a user added to it) is never replaced
// without --overwrite: simulate and run refuse it with one line naming it.
TEST(CliStrict, ExistingOutputIsReplacedOnlyWithOverwrite) {
  const auto out = TempDir() / "existing";
  std::filesystem::create_directories(out / "results");
  WriteFileAtomic(out / "results" / "mine.txt", "user's result");
  for (const std::string& command : {std::string("simulate --norender --quiet"),
                                     std::string("run --quiet")}) {
    const CommandResult r = RunLimbnav(command + " --out " + out.string());
    EXPECT_EQ(r.exit_code, 2) << command << ": " << r.out;
    EXPECT_NE(r.out.find(out.string() + ": exists"), std::string::npos)
        << r.out;
    EXPECT_NE(r.out.find("--overwrite"), std::string::npos) << r.out;
    EXPECT_EQ(CountLines(r.out), 1) << r.out;
    EXPECT_EQ(ReadFileToString(out / "results" / "mine.txt"), "user's result");
  }
  // An empty directory is not a dataset: it is used.
  const auto empty = TempDir() / "empty";
  std::filesystem::create_directories(empty);
  EXPECT_EQ(RunLimbnav("simulate --norender --quiet --out " + empty.string())
                .exit_code,
            0);
  EXPECT_TRUE(std::filesystem::exists(empty / "frames.csv"));
  const CommandResult r = RunLimbnav(
      "simulate --norender --quiet --overwrite --out " + out.string());
  EXPECT_EQ(r.exit_code, 0) << r.out;
  EXPECT_TRUE(std::filesystem::exists(out / "frames.csv"));
  EXPECT_FALSE(std::filesystem::exists(out / "results" / "mine.txt"));
  std::filesystem::remove_all(out);
  std::filesystem::remove_all(empty);
}

// A staging directory left by a process that no longer runs is removed
// (and named) by the next run; one of a running process is left alone.
TEST(CliStrict, StaleStagingDirectoriesAreRemovedAndReported) {
  const pid_t dead = ::fork();
  if (dead == 0) ::_exit(0);
  ASSERT_GT(dead, 0);
  ::waitpid(dead, nullptr, 0);
  const auto out = TempDir() / "staged";
  const auto stale = TempDir() / ("staged.tmp-" + std::to_string(dead) + "-0");
  const auto moved =
      TempDir() / ("staged.old.tmp-" + std::to_string(dead) + "-1");
  const auto live =
      TempDir() / ("staged.tmp-" + std::to_string(::getpid()) + "-0");
  for (const auto& d : {stale, moved, live}) {
    std::filesystem::create_directories(d / "images");
    WriteFileAtomic(d / "images" / "0000.png", "x");
  }
  // The moved-aside dataset of a killed Commit is restored, then refused
  // as an existing --out.
  const CommandResult r =
      RunLimbnav("simulate --norender --quiet --out " + out.string());
  EXPECT_NE(r.out.find("removed " + stale.string()), std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("restored " + out.string()), std::string::npos) << r.out;
  EXPECT_FALSE(std::filesystem::exists(stale));
  EXPECT_FALSE(std::filesystem::exists(moved));
  EXPECT_TRUE(std::filesystem::exists(out / "images" / "0000.png"));
  EXPECT_TRUE(std::filesystem::exists(live));
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find(out.string() + ": exists"), std::string::npos) << r.out;
  std::filesystem::remove_all(out);
  std::filesystem::remove_all(live);
}

// process on a dataset without any input for its frames: exit 2 naming
// the image folder, nothing written (it exited 0 with an empty
// measurements.csv).
TEST(CliStrict, ProcessWithoutImagesIsRefused) {
  const auto dir = TempDir() / "no_images";
  std::filesystem::create_directories(dir);
  const std::string recorded =
      std::string(LIMBNAV_SOURCE_DIR) + "/datasets/examples/recorded";
  std::filesystem::copy_file(recorded + "/frames.csv", dir / "frames.csv");
  std::filesystem::copy_file(recorded + "/calibration.yaml",
                             dir / "calibration.yaml");
  for (const std::string& frames :
       {std::string(""), std::string(" --frames 0,1")}) {
    const CommandResult r =
        RunLimbnav("process --quiet --dataset " + dir.string() +
                   " --images nominal" + frames);
    EXPECT_EQ(r.exit_code, 2) << frames << ": " << r.out;
    EXPECT_NE(r.out.find((dir / "images" / "nominal").string() +
                         ": no input for any of the"),
              std::string::npos)
        << r.out;
    EXPECT_EQ(CountLines(r.out), 1) << r.out;
    EXPECT_FALSE(std::filesystem::exists(dir / "results")) << frames;
  }
  std::filesystem::remove_all(dir);
}

// --evaluate on recorded data (no truth): the results are written, a note
// says there is nothing to evaluate, exit 0 (it exited 2 after the run).
TEST(CliStrict, EvaluateWithoutTruthSaysSoAndSucceeds) {
  const std::string example =
      std::string(LIMBNAV_SOURCE_DIR) + "/datasets/examples/recorded";
  const auto out = TempDir() / "evaluate";
  const CommandResult r =
      RunLimbnav("process --quiet --evaluate --dataset " + example +
                 " --images cam_a --pipeline nominal --out " + out.string());
  EXPECT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("--evaluate: nothing to evaluate"), std::string::npos)
      << r.out;
  EXPECT_TRUE(std::filesystem::exists(out / "measurements.csv"));
  EXPECT_FALSE(std::filesystem::exists(out / "evaluation.md"));
  std::filesystem::remove_all(out);
}

// design-arc prints each stage's progress (it printed nothing for minutes).
TEST(CliStrict, DesignArcReportsProgress) {
  const CommandResult r = RunLimbnav(
      "design-arc --days 1 --epoch_step_hours 6 --phase_step 0.05 "
      "--candidates 1");
  EXPECT_EQ(r.exit_code, 0) << r.out;
  for (const char* stage : {"design-arc (1/4)",
                            "design-arc (2/4)",
                            "design-arc (3/4)",
                            "design-arc (4/4)"}) {
    EXPECT_NE(r.out.find(stage), std::string::npos) << stage << ": " << r.out;
  }
  EXPECT_NE(r.out.find("best:"), std::string::npos) << r.out;
  const CommandResult quiet = RunLimbnav(
      "design-arc --quiet --days 1 --epoch_step_hours 6 "
      "--phase_step 0.05 --candidates 1");
  EXPECT_EQ(quiet.out.find("progress"), std::string::npos) << quiet.out;
}

}  // namespace
}  // namespace limbnav
