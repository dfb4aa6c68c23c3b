#include "perchland/io/trajectory_csv.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <vector>

#include "perchland/io/atomic_file.h"
#include "perchland/io/yaml_loader.h"
#include "perchland/model/dynamics.h"

namespace perchland {
namespace {
const char* const kColumns[] = {"t",       "x",       "z",       "u",  "w",    "theta",
                                "omega_y", "delta_e", "delta_t", "Va", "alpha"};
constexpr int kNumColumns = 11;
}  // namespace

void WriteTrajectoryCsv(const std::string& path, const Trajectory& t, const Wind& wind,
                        const AircraftParams* aircraft) {
  std::ostringstream out;
  {
    for (int c = 0; c < kNumColumns; ++c) out << (c ? "," : "") << kColumns[c];
    if (aircraft) out << ",lift,drag,moment";
    out << "\n";
    char buf[64];
    auto put = [&](double v) {
      std::snprintf(buf, sizeof(buf), ",%.17g", v);
      out << buf;
    };
    const int n = t.NumArcs();
    for (int k = 0; k <= n; ++k) {
      std::snprintf(buf, sizeof(buf), "%.17g", t.Time(k));
      out << buf;
      for (int i = 0; i < kStateSize; ++i) put(t.states(k, i));
      const int ku = std::min(k, n - 1);
      put(t.inputs(ku, kDeltaE));
      put(t.inputs(ku, kDeltaT));
      const AirData<double> a = ComputeAirData<double>(t.StateAt(k), wind);
      put(a.Va);
      put(a.alpha);
      if (aircraft) {
        const ForcesAndMoment<double> f =
            ComputeForces<double>(*aircraft, t.StateAt(k), t.InputAt(ku), wind);
        put(f.lift);
        put(f.drag);
        put(f.moment);
      }
      out << "\n";
    }
  }
  WriteTextFileAtomically(path, out.str());
}

Trajectory ReadTrajectoryCsv(const std::string& path, double tf) {
  std::ifstream file(path, std::ios::binary);
  if (!file) throw InputError(path + ": cannot open file");
  std::stringstream in;
  in << file.rdbuf();
  // A file cut short (a full disk, an interrupted copy) ends inside a line: every line the
  // writer writes ends with its newline.
  const std::string& text = in.str();
  if (!text.empty() && text.back() != '\n')
    throw InputError(path + ":" + std::to_string(std::count(text.begin(), text.end(), '\n') + 1) +
                     ": the last line has no end (the file is cut short)");
  std::string line;
  if (!std::getline(in, line)) throw InputError(path + ": empty file");
  std::vector<std::string> header;
  {
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) header.push_back(cell);
  }
  for (int c = 0; c < kNumColumns; ++c) {
    if (static_cast<int>(header.size()) <= c || header[c] != kColumns[c])
      throw InputError(path +
                       ": header must start with t,x,z,u,w,theta,omega_y,delta_e,"
                       "delta_t,Va,alpha (column " +
                       std::to_string(c + 1) + " is '" +
                       (static_cast<int>(header.size()) > c ? header[c] : "") + "')");
  }
  std::vector<std::array<double, kNumColumns>> rows;
  int lineno = 1;
  while (std::getline(in, line)) {
    ++lineno;
    if (line.empty()) continue;
    std::stringstream ss(line);
    std::string cell;
    std::array<double, kNumColumns> r{};
    for (int c = 0; c < kNumColumns; ++c) {
      if (!std::getline(ss, cell, ','))
        throw InputError(path + ":" + std::to_string(lineno) + ": missing column " + kColumns[c]);
      char* end = nullptr;
      r[c] = std::strtod(cell.c_str(), &end);
      if (end == cell.c_str() || (*end != '\0' && *end != '\r'))
        throw InputError(path + ":" + std::to_string(lineno) + ": column " + kColumns[c] +
                         ": not a number: '" + cell + "'");
      if (!std::isfinite(r[c]))
        throw InputError(path + ":" + std::to_string(lineno) + ": column " + kColumns[c] +
                         ": non-finite value");
    }
    rows.push_back(r);
  }
  if (rows.size() < 3) throw InputError(path + ": needs at least 3 rows");
  Trajectory t;
  t.dt = rows[1][0] - rows[0][0];
  if (!(t.dt > 0)) throw InputError(path + ": time must increase");
  for (size_t k = 1; k < rows.size(); ++k) {
    if (std::abs(rows[k][0] - rows[k - 1][0] - t.dt) > 1e-9 * std::max(1.0, rows[k][0]))
      throw InputError(path + ":" + std::to_string(k + 2) + ": non-uniform time step");
  }
  const int n = static_cast<int>(rows.size()) - 1;
  t.states.resize(n + 1, kStateSize);
  t.inputs.resize(n, kInputSize);
  for (int k = 0; k <= n; ++k) {
    for (int i = 0; i < kStateSize; ++i) t.states(k, i) = rows[k][1 + i];
    if (k < n) {
      t.inputs(k, kDeltaE) = rows[k][7];
      t.inputs(k, kDeltaT) = rows[k][8];
    }
  }
  t.tf_index = tf > 0 ? static_cast<int>(std::lround((tf - rows[0][0]) / t.dt)) : n;
  if (t.tf_index < 0 || t.tf_index > n)
    throw InputError(path + ": its " + std::to_string(n + 1) + " rows (t = " +
                     std::to_string(rows[0][0]) + " ... " + std::to_string(rows[n][0]) +
                     " s) do not reach t_f = " + std::to_string(tf) + " s");
  return t;
}

}  // namespace perchland
