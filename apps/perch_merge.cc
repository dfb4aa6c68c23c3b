// perch_merge: joins the shard directories of one Monte Carlo study (perch_track --shard=i/n,
// any order, from any machines) into the directory an unsharded run writes: every
// run_NNN.csv and run_NNN.json, and the same summary.json ("seconds" is the shards' sum).
//   perch_merge --out_dir=out/track out/shard_0 out/shard_1 out/shard_2 out/shard_3
// Exit 0 when merged, 2 when a shard is missing, partial, incomplete or of another study.
#include <gflags/gflags.h>
#include <glog/logging.h>

#include <iostream>
#include <string>
#include <vector>

#include "app_common.h"
#include "perchland/io/monte_carlo_study.h"

DEFINE_string(out_dir, "out/track", "output directory of the merged study");

int main(int argc, char** argv) {
  using namespace perchland;
  app::Init(&argc, &argv, "perch_merge: join perch_track --shard directories into one study");
  std::vector<std::string> dirs(argv + 1, argv + argc);
  if (dirs.empty()) {
    std::cerr << "perch_merge: no shard directories given (perch_merge --out_dir=OUT DIR...)\n";
    return 2;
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
