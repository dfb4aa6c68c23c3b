// The records --resume and perch_merge read back (run_NNN.json: ReadRunRecord; a generation
// study's solve: ReadStudyCaseResult) on any bytes: a record or nullopt, never an exception,
// a crash or a sanitizer report; a study record's trajectory of consistent shape.
#include <exception>

#include "fuzz_support.h"
#include "perchland/io/simulation_io.h"
#include "perchland/io/study_io.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace perchland;
  // The seeds hold the fingerprint "fp".
  const std::string path = fuzz::WriteInput(data, size, "record.json");
  try {
    ReadRunRecord(path, "fp");
    const std::optional<StudyCaseResult> r = ReadStudyCaseResult(path, "fp");
    if (r && r->trajectory.states.rows() > 0 &&
        r->trajectory.inputs.rows() + 1 != r->trajectory.states.rows())
      fuzz::Finding("ReadStudyCaseResult: states and inputs out of step");
  } catch (const std::exception& e) {
    fuzz::Finding(std::string("a record reader threw: ") + e.what());
  }
  return 0;
}
