// A generation study on disk (io/generation_study.h): bad options refused before anything is
// solved, the files of a one-case study, and a resumed study that recalls its solve exactly.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

#include "perchland/io/generation_study.h"
#include "test_support.h"

namespace perchland {
namespace {

using test::Aerosonde;
using test::Nominal;

std::string Read(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string TempDir(const char* name) {
  const std::string dir = std::filesystem::temp_directory_path().string() + "/perchland_" + name +
                          "_" + std::to_string(getpid());
  std::filesystem::remove_all(dir);
  return dir;
}

TEST(GenerationStudy, RefusesBadOptionsNamingThem) {
  GenerationStudyOptions o;
  o.directory.out_dir = TempDir("bad");
  o.kind = GenerationStudyKind::kWind;
  o.shard_count = 2;
  try {
    RunGenerationStudy(Aerosonde(), Nominal(), o);
    FAIL() << "a sharded wind study was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("continue from one another"), std::string::npos);
  }
  o = GenerationStudyOptions();
  o.directory.out_dir = TempDir("bad");
  o.start.spacing = 0.0;
  EXPECT_THROW(RunGenerationStudy(Aerosonde(), Nominal(), o), std::invalid_argument);
  o.start.spacing = 2.0;
  o.start.x_lo = -260.0;  // above x_hi
  EXPECT_THROW(RunGenerationStudy(Aerosonde(), Nominal(), o), std::invalid_argument);
  o = GenerationStudyOptions();
  o.directory.out_dir = TempDir("bad");
  o.start = {-280.0, -276.0, -200.0, -200.0, 2.0};
  o.shard_count = 4;  // 3 cases
  EXPECT_THROW(RunGenerationStudy(Aerosonde(), Nominal(), o), std::invalid_argument);
  EXPECT_FALSE(std::filesystem::exists(o.directory.out_dir)) << "files made for a refused study";
}

TEST(GenerationStudy, WritesItsFilesAndResumesFromItsRecords) {
  GenerationStudyOptions o;
  o.directory.out_dir = TempDir("one");
  o.start = {-280.0, -280.0, -200.0, -200.0, 2.0};  // one start
  o.study.generation.log_progress = false;
  int solved = 0;
  o.study.hooks.on_solved = [&](const std::string&, const StudyCaseResult&) { ++solved; };
  const GenerationStudyResult first = RunGenerationStudy(Aerosonde(), Nominal(), o);
  ASSERT_EQ(first.results.size(), 1u);
  EXPECT_EQ(first.cases_total, 1);
  EXPECT_EQ(first.feasible, 1) << first.results[0].reason;
  EXPECT_EQ(first.not_run, 0);
  EXPECT_EQ(solved, 1);
  const std::string dir = o.directory.out_dir;
  const std::string csv = Read(dir + "/study.csv");
  EXPECT_NE(csv.find("start_-280.0_-200.0,"), std::string::npos) << csv;
  EXPECT_TRUE(std::filesystem::exists(dir + "/cases/start_-280.0_-200.0/reference.csv"));
  EXPECT_NE(Read(dir + "/summary.json").find("\"feasible\": 1"), std::string::npos);
  // Resumed: nothing solved again, the same files.
  o.directory.resume = true;
  solved = 0;
  const GenerationStudyResult again = RunGenerationStudy(Aerosonde(), Nominal(), o);
  EXPECT_EQ(solved, 0);
  EXPECT_EQ(again.results[0].objective, first.results[0].objective);
  EXPECT_EQ(Read(dir + "/study.csv"), csv);
  // Another grid is another study: its record is not recalled.
  o.start.spacing = 4.0;
  RunGenerationStudy(Aerosonde(), Nominal(), o);
  EXPECT_EQ(solved, 1);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace perchland
