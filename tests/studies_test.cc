// The wind and start studies (studies/studies.h).
#include "perchland/studies/studies.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <string>
#include <vector>

#include "test_support.h"

namespace perchland {
namespace {

using test::Aerosonde;
using test::Nominal;
using test::NominalResult;
using test::ReintegratedViolation;

TEST(WindStudy, KeepsTheLowerOfTheSolveFromTheGuessAndTheChainBack) {
  // Headwinds -0.25 and -0.5: each from the guess, then -0.25 back from -0.5. Whichever wins,
  // a case is feasible, no higher than its own solve from the guess, and counts both solves.
  const std::vector<StudyCase> cases = WindStudyCases(Nominal(), -0.25, -0.5, 0.25);
  ASSERT_EQ(cases.size(), 2u);
  StudyOptions so;
  so.generation.log_progress = false;
  so.threads = 2;
  int last_done = 0, last_total = 0;
  so.progress = [&](int done, int total) {
    EXPECT_GT(done, last_done);
    last_done = done;
    last_total = total;
  };
  const GenerationOptions& o = so.generation;
  const std::vector<StudyCaseResult> study = RunWindStudy(Aerosonde(), cases, so);
  EXPECT_EQ(last_done, 3);  // two cases out, one back
  EXPECT_EQ(last_total, 3);
  const GenerationResult cold = GenerateLanding(Aerosonde(), cases[0].scenario, o);
  ASSERT_TRUE(cold.Feasible());
  ASSERT_EQ(study.size(), 2u);
  for (const StudyCaseResult& r : study) ASSERT_TRUE(r.Feasible()) << r.reason;
  EXPECT_LE(study[0].objective, cold.objective + 1e-9);
  EXPECT_GE(study[0].iterations, [&] {
    int n = 0;
    for (const StageReport& st : cold.stages) n += st.iterations;
    return n;
  }()) << "the weaker case's iterations count both solves";
  double gap = 0.0;
  EXPECT_LE(ReintegratedViolation(cases[0].scenario, study[0].trajectory, &gap), 1e-6);
  EXPECT_LE(gap, 1e-6);
}

TEST(StartStudy, NeighbourRoundsNeverRaiseAStartAndReachLowerBasins) {
  // A 3 x 2 block of the paper's grid. From the guess, (-278, -210) lands at J = 1209.3 and its
  // neighbour (-276, -210) at 1122.7; from that neighbour's landing (-278, -210) lands at
  // 1122.9 (measured). Each start must end no higher than its own solve from the guess, the
  // rounds' keys must be reported, and every landing re-integrates feasibly.
  const std::vector<StudyCase> cases =
      StartGridCases(Nominal(), -280.0, -276.0, -210.0, -208.0, 2.0);
  ASSERT_EQ(cases.size(), 6u);
  StudyOptions so;
  so.generation.log_progress = false;
  so.threads = 2;
  const std::vector<StudyCaseResult> cold = RunStudy(Aerosonde(), cases, so);
  std::vector<std::string> keys;
  so.hooks.on_solved = [&](const std::string& key, const StudyCaseResult&) { keys.push_back(key); };
  int last_done = 0, last_total = 0;
  so.progress = [&](int done, int total) {
    EXPECT_GT(done, last_done);
    last_done = done;
    last_total = total;
  };
  const std::vector<StudyCaseResult> study = RunStartStudy(Aerosonde(), cases, so);
  ASSERT_EQ(study.size(), cases.size());
  EXPECT_EQ(last_done, last_total);
  EXPECT_GT(last_total, 6) << "no neighbour round ran";
  EXPECT_NE(std::find(keys.begin(), keys.end(), "start_-278.0_-210.0/round1"), keys.end());
  int lowered = 0;
  for (size_t i = 0; i < cases.size(); ++i) {
    if (!cold[i].Feasible()) continue;
    ASSERT_TRUE(study[i].Feasible()) << cases[i].label;
    EXPECT_LE(study[i].objective, cold[i].objective + 1e-9) << cases[i].label;
    EXPECT_GE(study[i].iterations, cold[i].iterations) << "the rounds' solves count too";
    if (study[i].objective < cold[i].objective - 1e-6) {
      ++lowered;
      EXPECT_EQ(study[i].move, StudyMove::kNeighbourStart);
      EXPECT_STREQ(FoundByName(study[i]), "neighbour_start");
    }
    double gap = 0.0;
    EXPECT_LE(ReintegratedViolation(cases[i].scenario, study[i].trajectory, &gap), 1e-6);
    EXPECT_LE(gap, 1e-6);
  }
  EXPECT_GE(lowered, 1);
  const auto corner = std::find_if(study.begin(), study.end(), [](const StudyCaseResult& r) {
    return r.study_case.label == "start_-278.0_-210.0";
  });
  ASSERT_NE(corner, study.end());
  EXPECT_LT(corner->objective, 1150.0) << "the neighbour's basin was not reached";
  // Without rounds the study is RunStudy.
  so.progress = nullptr;
  so.hooks = StudyHooks();
  so.neighbour_rounds = 0;
  const std::vector<StudyCaseResult> none = RunStartStudy(Aerosonde(), cases, so);
  for (size_t i = 0; i < cases.size(); ++i) EXPECT_EQ(none[i].objective, cold[i].objective);
}

TEST(StartStudy, SameResultsOnOneOrTwoThreads) {
  // Two neighbouring starts, so that a neighbour round runs: the rounds' solves side by side
  // on two threads end where they end on one (the ThreadSanitizer build runs this one).
  const std::vector<StudyCase> cases =
      StartGridCases(Nominal(), -278.0, -276.0, -210.0, -210.0, 2.0);
  ASSERT_EQ(cases.size(), 2u);
  StudyOptions so;
  so.generation.log_progress = false;
  int total = 0;
  so.progress = [&](int, int t) { total = t; };
  so.threads = 1;
  const std::vector<StudyCaseResult> one = RunStartStudy(Aerosonde(), cases, so);
  EXPECT_GT(total, 2) << "no neighbour round ran";
  so.threads = 2;
  const std::vector<StudyCaseResult> two = RunStartStudy(Aerosonde(), cases, so);
  ASSERT_EQ(one.size(), 2u);
  ASSERT_EQ(two.size(), 2u);
  for (size_t i = 0; i < 2; ++i) {
    ASSERT_TRUE(one[i].Feasible()) << one[i].reason;
    EXPECT_EQ(one[i].objective, two[i].objective) << cases[i].label;
    EXPECT_EQ(one[i].move, two[i].move) << cases[i].label;
    EXPECT_EQ(one[i].iterations, two[i].iterations) << cases[i].label;
  }
}

TEST(StudyMove, FoundByNamesParseBack) {
  StudyCaseResult r;
  for (StudyMove m :
       {StudyMove::kFromTheGuess, StudyMove::kChainBack, StudyMove::kNeighbourStart}) {
    for (int s = 0; s <= static_cast<int>(GenerationStage::kFeasibilityRestoration); ++s) {
      r.move = m;
      r.stage = static_cast<GenerationStage>(s);
      StudyMove move;
      GenerationStage stage;
      ASSERT_TRUE(ParseFoundBy(FoundByName(r), &move, &stage)) << FoundByName(r);
      EXPECT_EQ(move, m);
      if (m == StudyMove::kFromTheGuess) {
        EXPECT_EQ(stage, r.stage);
      }
    }
  }
  StudyMove move;
  GenerationStage stage;
  EXPECT_FALSE(ParseFoundBy("chain back", &move, &stage));
}

}  // namespace
}  // namespace perchland
