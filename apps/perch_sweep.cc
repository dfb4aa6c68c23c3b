// perch_sweep: feasibility studies of the landing generator.
//   perch_sweep --study=wind  [--wind_from=2 --wind_to=-6 --wind_step=1]
//   perch_sweep --study=start [--x_lo=-290 --x_hi=-270 --z_lo=-210 --z_hi=-190 --spacing=2]
// Writes cases/<label>/reference.csv (feasible cases), study.csv and summary.json; exit 0
// when the study ran (its outcome is in the files), 2 on bad input.
#include <gflags/gflags.h>
#include <glog/logging.h>

#include <cmath>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "app_common.h"
#include "perchland/io/summary_json.h"
#include "perchland/io/trajectory_csv.h"
#include "perchland/io/yaml_loader.h"
#include "perchland/studies.h"
#include "progress.h"

DEFINE_string(study, "start", "wind or start");
DEFINE_string(aircraft, "", "aircraft YAML (default: data/aircraft/aerosonde.yaml)");
DEFINE_string(scenario, "", "scenario YAML (default: data/scenarios/nominal.yaml)");
DEFINE_double(wind_from, 2.0, "wind study: first u_s [m/s]");
DEFINE_double(wind_to, -6.0, "wind study: last u_s [m/s]");
DEFINE_double(wind_step, 1.0, "wind study: step [m/s]");
DEFINE_double(x_lo, -290.0, "start study: lowest x0 [m]");
DEFINE_double(x_hi, -270.0, "start study: highest x0 [m]");
DEFINE_double(z_lo, -210.0, "start study: lowest z0 [m]");
DEFINE_double(z_hi, -190.0, "start study: highest z0 [m]");
DEFINE_double(spacing, 2.0, "start study: grid spacing [m]");
DEFINE_int32(threads, 0, "worker threads (0: all cores)");
DEFINE_string(out_dir, "out/sweep", "output directory");

int main(int argc, char** argv) {
  using namespace perchland;
  app::Init(&argc, &argv, "perch_sweep: wind and start-position feasibility studies");
  AircraftParams aircraft;
  std::vector<StudyCase> cases;
  try {
    aircraft = app::LoadAircraftOrDefault(FLAGS_aircraft);
    const Scenario base = app::LoadScenarioOrDefault(FLAGS_scenario);
    const std::pair<const char*, double> numeric[] = {
        {"wind_from", FLAGS_wind_from}, {"wind_to", FLAGS_wind_to}, {"wind_step", FLAGS_wind_step},
        {"x_lo", FLAGS_x_lo},           {"x_hi", FLAGS_x_hi},       {"z_lo", FLAGS_z_lo},
        {"z_hi", FLAGS_z_hi},           {"spacing", FLAGS_spacing}};
    for (const auto& [name, value] : numeric) app::RequireFinite(name, value);
    if (FLAGS_study == "wind") {
      if (!(std::abs(FLAGS_wind_step) > 0)) throw InputError("--wind_step: must not be zero");
      cases = WindStudyCases(base, FLAGS_wind_from, FLAGS_wind_to, FLAGS_wind_step);
    } else if (FLAGS_study == "start") {
      if (!(FLAGS_spacing > 0)) throw InputError("--spacing: must be positive");
      if (FLAGS_x_lo > FLAGS_x_hi || FLAGS_z_lo > FLAGS_z_hi)
        throw InputError("--x_lo/--z_lo: must not exceed --x_hi/--z_hi");
      cases = StartGridCases(base, FLAGS_x_lo, FLAGS_x_hi, FLAGS_z_lo, FLAGS_z_hi, FLAGS_spacing);
    } else {
      throw InputError("--study: expected wind or start, got '" + FLAGS_study + "'");
    }
    for (const StudyCase& c : cases) ThrowIfProblems(c.label, ValidateScenario(c.scenario));
    app::MakeDirectories(FLAGS_out_dir + "/cases");
  } catch (const std::exception& e) {
    std::cerr << "perch_sweep: " << e.what() << "\n";
    return 2;
  }
  GenerationOptions options;
  options.log_progress = false;
  const auto progress = [](int done, int total) { app::ShowProgress(done, total, "cases"); };
  const auto results = FLAGS_study == "wind"
                           ? RunWindStudy(aircraft, cases, options, FLAGS_threads, progress)
                           : RunStudy(aircraft, cases, options, FLAGS_threads, progress);

  std::ostringstream csv;
  csv << "label,x0,z0,wind_us,tf,status,objective,solve_seconds,iterations,max_defect,"
         "max_violation,deep_stall_alpha_deg,z_tf,Va_tf,found_by\n";
  nlohmann::json infeasible = nlohmann::json::array();
  int feasible = 0;
  double seconds = 0.0;
  try {
    for (const StudyCaseResult& r : results) {
      const Scenario& s = r.study_case.scenario;
      char line[512];
      std::snprintf(line, sizeof(line),
                    "%s,%.17g,%.17g,%.17g,%.17g,%s,%.17g,%.6g,%d,%.6g,%.6g,%.10g,%.17g,%.17g,%s\n",
                    r.study_case.label.c_str(), s.x0, s.z0, s.wind_us, s.tf,
                    GenerationStatusName(r.status), r.objective, r.solve_seconds, r.iterations,
                    r.max_defect, r.max_violation, r.deep_stall_alpha * 180 / M_PI, r.z_tf,
                    r.airspeed_tf, r.found_by.c_str());
      csv << line;
      seconds += r.solve_seconds;
      if (r.Feasible()) {
        ++feasible;
        const std::string dir = FLAGS_out_dir + "/cases/" + r.study_case.label;
        app::MakeDirectories(dir);
        WriteTrajectoryCsv(dir + "/reference.csv", r.trajectory, Wind{s.wind_us, s.wind_ws, 0, 0},
                           &aircraft);
      } else {
        infeasible.push_back({{"label", r.study_case.label}, {"reason", r.reason}});
      }
    }
    WriteTextFileAtomically(FLAGS_out_dir + "/study.csv", csv.str());
    nlohmann::json j;
    j["study"] = FLAGS_study;
    j["cases"] = results.size();
    j["feasible"] = feasible;
    j["infeasible"] = infeasible;
    j["solve_seconds_total"] = seconds;
    WriteTextFileAtomically(FLAGS_out_dir + "/summary.json", j.dump(2) + "\n");
  } catch (const std::exception& e) {
    std::cerr << "perch_sweep: " << e.what() << "\n";
    return 2;
  }
  std::cout << FLAGS_study << " study: " << feasible << " of " << results.size()
            << " feasible; wrote " << FLAGS_out_dir << "/study.csv and summary.json\n";
  return 0;
}
