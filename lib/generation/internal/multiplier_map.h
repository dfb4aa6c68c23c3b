// Multipliers of one shooting problem carried over to another of the same structure whose
// nodes map onto its nodes: the warm starts of a re-plan (the plan's multipliers shifted by the
// arcs flown) and of the arrival-time search's steps (a landing's, stretched by a few arcs).
#ifndef PERCHLAND_GENERATION_INTERNAL_MULTIPLIER_MAP_H_
#define PERCHLAND_GENERATION_INTERNAL_MULTIPLIER_MAP_H_

#include <algorithm>
#include <cmath>

#include "perchland/ocp/multipliers.h"
#include "perchland/ocp/transcription.h"

namespace perchland {
namespace internal {

// `m` of the problem `from` as multipliers of `to` (both finalized): node j of `to` (j = 1..N)
// takes the node rows of node node_of(j) of `from`, arc j (its defect and its input rows)
// those of arc node_of(j) of `from`, each clamped into `from`'s range. False (and *out
// untouched) when `m` is not sized for `from` or a node's rows differ in number.
template <typename NodeOf>
bool MapMultipliers(const ShootingTranscription& from, const ShootingTranscription& to,
                    const Multipliers& m, NodeOf node_of, Multipliers* out) {
  if (m.lambda.size() != kStateSize * from.num_arcs || m.mu.size() != from.NumInequalities())
    return false;
  const int per_arc = to.input_constraints ? to.input_constraints->Size() : 0;
  if (per_arc != (from.input_constraints ? from.input_constraints->Size() : 0)) return false;
  auto node = [&](int j) { return std::clamp(node_of(j), 1, from.num_arcs); };
  auto arc = [&](int j, int first) { return std::clamp(node_of(j), first, from.num_arcs - 1); };
  Multipliers r;
  r.lambda.resize(kStateSize * to.num_arcs);
  r.mu.resize(to.NumInequalities());
  for (int j = 1; j <= to.num_arcs; ++j) {
    const auto& a = to.node_constraints[j];
    const auto& b = from.node_constraints[node(j)];
    const int rows = a ? a->Size() : 0;
    if (rows != (b ? b->Size() : 0)) return false;
    r.mu.segment(to.NodeRowOffset(j), rows) = m.mu.segment(from.NodeRowOffset(node(j)), rows);
  }
  for (int j = 0; j < to.num_arcs; ++j)
    r.lambda.segment<kStateSize>(kStateSize * j) =
        m.lambda.segment<kStateSize>(kStateSize * arc(j, 0));
  for (int j = to.FirstFreeInput(); j < to.num_arcs; ++j)
    r.mu.segment(to.InputRowOffset(j), per_arc) =
        m.mu.segment(from.InputRowOffset(arc(j, from.FirstFreeInput())), per_arc);
  *out = std::move(r);
  return true;
}

// The node of a problem with t_f at node from_tf that node j of one with t_f at node to_tf
// stands for: the approach stretched (j from_tf / to_tf, rounded), the prediction part after
// t_f kept (the map of TimeStretchedGuess).
inline int StretchedNode(int j, int to_tf, int from_tf) {
  return j <= to_tf ? static_cast<int>(std::lround(static_cast<double>(j) * from_tf / to_tf))
                    : from_tf + (j - to_tf);
}

}  // namespace internal
}  // namespace perchland

#endif  // PERCHLAND_GENERATION_INTERNAL_MULTIPLIER_MAP_H_
