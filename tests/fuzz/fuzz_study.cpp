// Fuzzes the study reader: any bytes as a study file. load_study documents InputError for a bad
// file; any other exception, a crash, a hang, a leak or a sanitizer report is a finding.
#include <cstdint>

#include "studies/input/config.h"
#include "studies/input/robot_file.h"
#include "studies/input/study_file.h"
#include "tests/fuzz/fuzz_support.h"

// OpenCASCADE's one-time STEP set-up, before the first input (fuzz_support.h).
extern "C" int LLVMFuzzerInitialize(int*, char***) {
  stewie::fuzz::read_step_once_before_inputs();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = stewie::fuzz::write_input(data, size, "study.yaml");
  try {
    (void)stewie::studies::load_study(path);
  } catch (const stewie::studies::InputError&) {
    // a bad study file, reported as the reader documents
  }
  return 0;
}
