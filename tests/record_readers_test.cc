// The records --resume and perch_merge read back (io/simulation_io.h: ReadRunRecord;
// io/study_io.h: ReadStudyCaseResult) refuse a count or index that is not an integer in range
// (a float, a number past int) instead of converting it: the case libFuzzer found in CI,
// "status": 9.78e46, was a float-to-int cast out of range (undefined behaviour).
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <string>

#include "perchland/io/simulation_io.h"
#include "perchland/io/study_io.h"

namespace perchland {
namespace {

nlohmann::json ReadJson(const std::string& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

void WriteJson(const std::string& path, const nlohmann::json& j) {
  std::ofstream(path) << j.dump();
}

TEST(RecordReaders, AStudyRecordWithANonIntegerCountIsRefused) {
  StudyCaseResult r;
  r.status = GenerationStatus::kConverged;
  r.iterations = 548;
  r.trajectory.dt = 0.1;
  r.trajectory.tf_index = 1;
  r.trajectory.states = StateMatrix::Zero(2, kStateSize);
  r.trajectory.inputs = InputMatrix::Zero(1, kInputSize);
  const std::string path = ::testing::TempDir() + "/study_record.json";
  WriteStudyCaseResult(path, r, "fp");
  const nlohmann::json good = ReadJson(path);
  ASSERT_TRUE(ReadStudyCaseResult(path, "fp").has_value());
  EXPECT_EQ(ReadStudyCaseResult(path, "fp")->iterations, 548);

  for (const char* key : {"status", "iterations", "tf_index"}) {
    for (const nlohmann::json& bad :
         {nlohmann::json(9.78294e46), nlohmann::json(2.5), nlohmann::json(-1e300),
          nlohmann::json(1.0), nlohmann::json(std::uint64_t{1} << 40), nlohmann::json("3")}) {
      nlohmann::json j = good;
      j[key] = bad;
      WriteJson(path, j);
      EXPECT_FALSE(ReadStudyCaseResult(path, "fp").has_value()) << key << " = " << bad.dump();
    }
  }
}

TEST(RecordReaders, ARunRecordWithANonIntegerCountIsRefused) {
  RunRecord r;
  r.seed = 4;
  r.replans = 3;
  r.rows = 0;
  const std::string path = ::testing::TempDir() + "/run_record.json";
  WriteRunRecord(path, r, "fp");
  const nlohmann::json good = ReadJson(path);
  ASSERT_TRUE(ReadRunRecord(path, "fp").has_value());
  EXPECT_EQ(ReadRunRecord(path, "fp")->seed, 4u);

  for (const char* key : {"seed", "over_budget_steps", "rows", "replans", "replans_late"}) {
    for (const nlohmann::json& bad : {nlohmann::json(9.78294e46), nlohmann::json(-1.5),
                                      nlohmann::json(std::uint64_t{1} << 63)}) {
      nlohmann::json j = good;
      j[key] = bad;
      WriteJson(path, j);
      const bool refused = !ReadRunRecord(path, "fp").has_value();
      // A seed is 64-bit: 2^63 fits it.
      if (std::string(key) == "seed" && bad.is_number_unsigned()) {
        EXPECT_FALSE(refused);
      } else {
        EXPECT_TRUE(refused) << key << " = " << bad.dump();
      }
    }
  }
  // A negative seed does not fit the unsigned seed.
  nlohmann::json j = good;
  j["seed"] = -1;
  WriteJson(path, j);
  EXPECT_FALSE(ReadRunRecord(path, "fp").has_value());
}

}  // namespace
}  // namespace perchland
