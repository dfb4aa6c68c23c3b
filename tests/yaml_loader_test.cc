#include "perchland/io/yaml_loader.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>
#include <string>

namespace perchland {
namespace {

const std::string kAircraft = PERCHLAND_DATA_DIR "/aircraft/aerosonde.yaml";
const std::string kScenario = PERCHLAND_DATA_DIR "/scenarios/nominal.yaml";

std::string Slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Writes `text` with `from` replaced by `to` (which must occur) into a scratch file.
std::string Variant(const std::string& original, const std::string& from, const std::string& to) {
  std::string text = Slurp(original);
  const size_t pos = text.find(from);
  EXPECT_NE(pos, std::string::npos) << "fixture text not found: " << from;
  if (pos != std::string::npos) text.replace(pos, from.size(), to);
  const std::string path = ::testing::TempDir() + "/variant_" +
                           ::testing::UnitTest::GetInstance()->current_test_info()->name() +
                           ".yaml";
  std::ofstream(path) << text;
  return path;
}

// Loading throws an InputError whose message names the file and contains every `parts`.
template <typename Loader>
void ExpectError(Loader load, const std::string& path, std::initializer_list<std::string> parts) {
  try {
    load(path);
    ADD_FAILURE() << "no error for " << path;
  } catch (const InputError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(path), std::string::npos) << msg;
    for (const auto& p : parts) EXPECT_NE(msg.find(p), std::string::npos) << msg;
  }
}

TEST(LoadAircraft, ReadsEverySpecParameter) {
  const AircraftParams a = LoadAircraft(kAircraft);
  EXPECT_EQ(a.mass, 13.5);
  EXPECT_EQ(a.Jy, 1.135);
  EXPECT_EQ(a.S_prop, 0.2027);
  EXPECT_EQ(a.Cm_delta_e, -0.5);
  EXPECT_EQ(a.alpha0_blend, 0.4712);
  EXPECT_NEAR(a.AspectRatio(), 2.8956 * 2.8956 / 0.55, 1e-12);
}

TEST(LoadScenario, ReadsNominal) {
  const Scenario s = LoadScenario(kScenario);
  EXPECT_EQ(s.x0, -280);
  EXPECT_EQ(s.z0, -200);
  EXPECT_EQ(s.ArcsToTf(), 240);
  EXPECT_EQ(s.TotalArcs(), 245);
  EXPECT_NEAR(s.generation.at_tf.alpha.lo, M_PI / 2, 1e-12);
  EXPECT_EQ(s.generation.at_tf.airspeed.hi, 7.0);
  EXPECT_EQ(s.generation.before_tf.x.lo, -kInf);
  EXPECT_EQ(s.generation.before_tf.x.hi, 0.0);
  EXPECT_EQ(s.generation.after_tf.x.hi, kInf);
  EXPECT_NEAR(s.delta_e.lo, -40 * M_PI / 180, 1e-12);
  EXPECT_EQ(s.nmpc.Qx[0], 200);
  EXPECT_EQ(s.gusts.clip, 0.2);
}

TEST(LoadAircraft, MissingKey) {
  ExpectError(LoadAircraft, Variant(kAircraft, "Jy: 1.135", "# Jy gone"), {"Jy", "missing key"});
}

TEST(LoadAircraft, NonNumeric) {
  ExpectError(LoadAircraft, Variant(kAircraft, "mass: 13.5", "mass: heavy"),
              {"mass", "not a number"});
}

TEST(LoadAircraft, NonFinite) {
  ExpectError(LoadAircraft, Variant(kAircraft, "S: 0.55", "S: .nan"), {"S", "non-finite"});
  ExpectError(LoadAircraft, Variant(kAircraft, "S: 0.55", "S: .inf"), {"S", "non-finite"});
}

TEST(LoadAircraft, NegativeMassAreaInertia) {
  ExpectError(LoadAircraft, Variant(kAircraft, "mass: 13.5", "mass: -13.5"),
              {"mass", "must be positive"});
  ExpectError(LoadAircraft, Variant(kAircraft, "S: 0.55", "S: -0.55"), {"S", "must be positive"});
  ExpectError(LoadAircraft, Variant(kAircraft, "Jy: 1.135", "Jy: 0"), {"Jy", "must be positive"});
}

TEST(LoadAircraft, UnknownKeyIsAnError) {
  ExpectError(LoadAircraft, Variant(kAircraft, "Cm_q: -3.6", "Cm_q: -3.6\nCmq_typo: 1"),
              {"Cmq_typo", "unknown key"});
}

TEST(LoadScenario, MalformedYaml) {
  ExpectError(LoadScenario, Variant(kScenario, "  x: -280", "  x: [-280"), {"malformed YAML"});
}

TEST(LoadScenario, AKeyThatIsNotANameIsAnError) {
  // Found by fuzzing: a complex key ("? [...]") threw yaml-cpp's BadConversion.
  ExpectError(LoadScenario, Variant(kScenario, "  z: [-4.7, -1.7]", "? z: [-4.7, -1.7]"),
              {"a key that is not a name"});
  ExpectError(LoadAircraft, Variant(kAircraft, "mass: 13.5", "? [mass]: 13.5"),
              {"a key that is not a name"});
}

TEST(LoadScenario, MissingNestedKey) {
  ExpectError(LoadScenario, Variant(kScenario, "  dt: 0.1 ", "  # no dt "),
              {"timing.dt", "missing key"});
}

TEST(LoadScenario, LowerBoundAboveUpper) {
  ExpectError(LoadScenario, Variant(kScenario, "z: [-4.2, -2.2]", "z: [-2.2, -4.2]"),
              {"generation.at_tf.z", "lower bound"});
}

TEST(LoadScenario, NonFiniteBound) {
  ExpectError(LoadScenario, Variant(kScenario, "alpha_deg: [90, 110]", "alpha_deg: [.nan, 110]"),
              {"generation.at_tf.alpha_deg[0]", "non-finite"});
}

TEST(LoadScenario, TypoInConstraintSet) {
  ExpectError(LoadScenario,
              Variant(kScenario, "    theta_deg: [0, 150]", "    theta_dge: [0, 150]"),
              {"generation.before_tf.theta_dge", "unknown key"});
}

TEST(LoadScenario, TfNotMultipleOfDt) {
  ExpectError(LoadScenario, Variant(kScenario, "tf: 24 ", "tf: 24.05 "),
              {"timing.tf", "multiple of timing.dt"});
}

TEST(LoadScenario, FreeArrivalTime) {
  const Scenario s = LoadScenario(Variant(kScenario, "tf: 24 ", "tf: [15, 90]\n  tf_start: 30 "));
  ASSERT_TRUE(s.tf_range.has_value());
  EXPECT_EQ(s.tf_range->lo, 15.0);
  EXPECT_EQ(s.tf_range->hi, 90.0);
  EXPECT_EQ(s.tf, 30.0);
  EXPECT_FALSE(LoadScenario(kScenario).tf_range.has_value());
  ExpectError(LoadScenario, Variant(kScenario, "tf: 24 ", "tf: [90, 15] "),
              {"timing.tf", "lower bound"});
  ExpectError(LoadScenario, Variant(kScenario, "tf: 24 ", "tf: [15, null] "),
              {"timing.tf (upper end)", "non-finite"});
  ExpectError(LoadScenario, Variant(kScenario, "tf: 24 ", "tf: 24\n  tf_start: 30 "),
              {"timing.tf_start", "only with a free t_f"});
}

TEST(LoadScenario, NegativeIntensityAndBadHorizon) {
  ExpectError(LoadScenario, Variant(kScenario, "sigma_u: 1.06", "sigma_u: -1"), {"gusts.sigma_u"});
  ExpectError(LoadScenario, Variant(kScenario, "horizon: 5", "horizon: 2.5"),
              {"nmpc.horizon", "positive integer"});
}

TEST(LoadScenario, MissingFile) {
  ExpectError(LoadScenario, std::string("/nonexistent/scenario.yaml"), {"cannot open"});
}

}  // namespace
}  // namespace perchland
