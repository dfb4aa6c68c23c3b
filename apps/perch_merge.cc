// perch_merge: joins the shard directories of one study (perch_track or perch_sweep
// --shard=i/n, any order, from any machines) into the directory an unsharded run writes.
// perch_track shards: every run_NNN.csv and run_NNN.json and the same summary.json
// ("seconds" is the shards' sum). perch_sweep shards: perch_sweep (beside this program) is
// run with the flags the shards recorded and --merge_from, which writes the unsharded
// study's files from the shards' records without solving them again (the start study's
// neighbour rounds, which cross the shards, run there).
//   perch_merge --out_dir=out/track out/shard_0 out/shard_1 out/shard_2 out/shard_3
// Exit 0 when merged, 2 when a shard is missing, partial, incomplete or of another study.
#include <gflags/gflags.h>
#include <glog/logging.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "app_common.h"
#include "perchland/io/monte_carlo_study.h"

DEFINE_string(out_dir, "out/track", "output directory of the merged study");

namespace {

// The flags of a perch_sweep shard (its summary.json's "shard" block), or none for a
// perch_track shard.
std::optional<std::vector<std::string>> SweepShardFlags(const std::string& dir) {
  std::ifstream in(dir + "/summary.json");
  if (!in) return std::nullopt;
  try {
    const nlohmann::json j = nlohmann::json::parse(in);
    if (!j.contains("study") || !j.contains("shard")) return std::nullopt;
    return j.at("shard").at("flags").get<std::vector<std::string>>();
  } catch (const nlohmann::json::exception&) {
    return std::nullopt;
  }
}

// Runs perch_sweep from this program's directory with `flags`; its exit status.
int RunSweepMerge(const char* self, std::vector<std::string> flags,
                  const std::vector<std::string>& dirs) {
  std::string sources;
  for (const std::string& d : dirs) sources += (sources.empty() ? "" : ",") + d;
  const std::string sweep = (std::filesystem::path(self).parent_path() / "perch_sweep").string();
  flags.insert(flags.begin(), sweep);
  flags.push_back("--merge_from=" + sources);
  flags.push_back("--out_dir=" + FLAGS_out_dir);
  std::vector<char*> args;
  for (std::string& f : flags) args.push_back(f.data());
  args.push_back(nullptr);
  const pid_t pid = fork();
  if (pid == 0) {
    execv(sweep.c_str(), args.data());
    std::perror(("perch_merge: " + sweep).c_str());
    _exit(127);
  }
  int status = 0;
  if (pid < 0 || waitpid(pid, &status, 0) < 0) return 2;
  return WIFEXITED(status) ? WEXITSTATUS(status) : 2;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace perchland;
  app::Init(&argc, &argv, "perch_merge: join perch_track --shard directories into one study");
  std::vector<std::string> dirs(argv + 1, argv + argc);
  if (dirs.empty()) {
    std::cerr << "perch_merge: no shard directories given (perch_merge --out_dir=OUT DIR...)\n";
    return 2;
  }
  if (const auto flags = SweepShardFlags(dirs.front())) {
    for (const std::string& d : dirs)
      if (!SweepShardFlags(d) || *SweepShardFlags(d) != *flags) {
        std::cerr << "perch_merge: " << d << ": not a shard of the same perch_sweep study as "
                  << dirs.front() << "\n";
        return 2;
      }
    return RunSweepMerge(argv[0], *flags, dirs);
  }
  try {
    const MonteCarloSummary sum = MergeMonteCarloShards(dirs, FLAGS_out_dir);
    if (app::Verbose())
      std::cout << sum.BriefReport() << "\nwrote " << FLAGS_out_dir << "/summary.json and "
                << sum.runs << " run_NNN.csv from " << dirs.size() << " shards\n";
  } catch (const std::exception& e) {
    std::cerr << "perch_merge: " << e.what() << "\n";
    return 2;
  }
  return 0;
}
