// One solve of a generation study on disk: every field of StudyCaseResult but the case
// itself, the trajectory included, each double exactly (17 significant digits), with a
// fingerprint of the settings it was solved with. What perch_sweep --resume reads back.
#ifndef PERCHLAND_IO_STUDY_IO_H_
#define PERCHLAND_IO_STUDY_IO_H_

#include <optional>
#include <string>

#include "perchland/studies/studies.h"

namespace perchland {

// Written atomically.
void WriteStudyCaseResult(const std::string& path, const StudyCaseResult& result,
                          const std::string& fingerprint);

// The result at `path` when it exists, parses and holds `fingerprint`; nullopt otherwise.
// study_case is left empty (the caller knows the case).
std::optional<StudyCaseResult> ReadStudyCaseResult(const std::string& path,
                                                   const std::string& fingerprint);

}  // namespace perchland

#endif  // PERCHLAND_IO_STUDY_IO_H_
