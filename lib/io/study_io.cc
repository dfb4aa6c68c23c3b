#include "perchland/io/study_io.h"

#include <fstream>
#include <nlohmann/json.hpp>
#include <vector>

#include "perchland/io/internal/json_integer.h"
#include "perchland/io/summary_json.h"

namespace perchland {

void WriteStudyCaseResult(const std::string& path, const StudyCaseResult& r,
                          const std::string& fingerprint) {
  const Trajectory& t = r.trajectory;
  std::vector<double> states(t.states.data(), t.states.data() + t.states.size());
  std::vector<double> inputs(t.inputs.data(), t.inputs.data() + t.inputs.size());
  const nlohmann::json j = {{"fingerprint", fingerprint},
                            {"status", static_cast<int>(r.status)},
                            {"reason", r.reason},
                            {"objective", r.objective},
                            {"solve_seconds", r.solve_seconds},
                            {"iterations", r.iterations},
                            {"max_defect", r.max_defect},
                            {"max_violation", r.max_violation},
                            {"deep_stall_alpha", r.deep_stall_alpha},
                            {"z_tf", r.z_tf},
                            {"airspeed_tf", r.airspeed_tf},
                            {"found_by", FoundByName(r)},
                            {"dt", t.dt},
                            {"tf_index", t.tf_index},
                            {"states", states},
                            {"inputs", inputs}};
  WriteTextFileAtomically(path, j.dump() + "\n");
}

std::optional<StudyCaseResult> ReadStudyCaseResult(const std::string& path,
                                                   const std::string& fingerprint) {
  std::ifstream in(path);
  if (!in) return std::nullopt;
  try {
    const nlohmann::json j = nlohmann::json::parse(in);
    if (j.at("fingerprint").get<std::string>() != fingerprint) return std::nullopt;
    StudyCaseResult r;
    const int status = internal::JsonInteger<int>(j, "status");
    if (status < 0 || status > static_cast<int>(GenerationStatus::kInvalidInput))
      return std::nullopt;
    r.status = static_cast<GenerationStatus>(status);
    r.reason = j.at("reason").get<std::string>();
    r.objective = j.at("objective").get<double>();
    r.solve_seconds = j.at("solve_seconds").get<double>();
    r.iterations = internal::JsonInteger<int>(j, "iterations");
    r.max_defect = j.at("max_defect").get<double>();
    r.max_violation = j.at("max_violation").get<double>();
    r.deep_stall_alpha = j.at("deep_stall_alpha").get<double>();
    r.z_tf = j.at("z_tf").get<double>();
    r.airspeed_tf = j.at("airspeed_tf").get<double>();
    if (!ParseFoundBy(j.at("found_by").get<std::string>(), &r.move, &r.stage)) return std::nullopt;
    r.trajectory.dt = j.at("dt").get<double>();
    r.trajectory.tf_index = internal::JsonInteger<int>(j, "tf_index");
    const std::vector<double> states = j.at("states").get<std::vector<double>>();
    const std::vector<double> inputs = j.at("inputs").get<std::vector<double>>();
    if (states.size() % kStateSize || inputs.size() % kInputSize) return std::nullopt;
    const int nodes = static_cast<int>(states.size() / kStateSize);
    const int arcs = static_cast<int>(inputs.size() / kInputSize);
    if (nodes > 0 && arcs + 1 != nodes) return std::nullopt;
    r.trajectory.states = Eigen::Map<const StateMatrix>(states.data(), nodes, kStateSize);
    r.trajectory.inputs = Eigen::Map<const InputMatrix>(inputs.data(), arcs, kInputSize);
    return r;
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

}  // namespace perchland
