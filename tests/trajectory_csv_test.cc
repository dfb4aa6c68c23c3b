// Reference files (io/trajectory_csv.h).
#include "perchland/io/trajectory_csv.h"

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

TEST(TrajectoryCsv, RoundTripsAtFullPrecision) {
  const Trajectory& t = NominalResult().trajectory;
  const std::string path = ::testing::TempDir() + "/reference.csv";
  WriteTrajectoryCsv(path, t, Wind());
  const Trajectory back = ReadTrajectoryCsv(path, 24.0);
  EXPECT_EQ(back.tf_index, 240);
  EXPECT_DOUBLE_EQ(back.dt, t.dt);
  EXPECT_EQ((back.states - t.states).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ((back.inputs - t.inputs).cwiseAbs().maxCoeff(), 0.0);
}

TEST(TrajectoryCsv, RejectsMissingColumnsAndNaN) {
  const std::string path = ::testing::TempDir() + "/bad.csv";
  {
    std::FILE* f = std::fopen(path.c_str(), "w");
    std::fputs("t,x,z\n0,1,2\n", f);
    std::fclose(f);
  }
  EXPECT_THROW(ReadTrajectoryCsv(path), InputError);
  {
    std::FILE* f = std::fopen(path.c_str(), "w");
    std::fputs("t,x,z,u,w,theta,omega_y,delta_e,delta_t,Va,alpha\n", f);
    std::fputs("0,0,0,0,0,0,0,0,0,0,0\n0.1,nan,0,0,0,0,0,0,0,0,0\n0.2,0,0,0,0,0,0,0,0,0,0\n", f);
    std::fclose(f);
  }
  try {
    ReadTrajectoryCsv(path);
    ADD_FAILURE() << "NaN accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(":3: column x"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace perchland
