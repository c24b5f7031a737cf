// libFuzzer targets of the three input readers (built with clang when
// KINOATLAS_FUZZ is on; run by ctest for a few seconds each, see
// tests/fuzz/run_libfuzzer.sh). The one outcome a reader may have besides
// success is an InputError: any other exception, a crash, a leak or
// undefined behaviour (the sanitizers) is a finding.
//
// KINOATLAS_FUZZ_TARGET selects the reader: 1 model, 2 problem, 3 trajectory.

#include <kinoatlas/core/error.hpp>
#include <kinoatlas/io/trajectory_file.hpp>
#include <kinoatlas/model/model_io.hpp>
#include <kinoatlas/planning/check.hpp>
#include <kinoatlas/planning/problem_io.hpp>

#include <cstddef>
#include <cstdint>
#include <string>

namespace {

using namespace kinoatlas;

void read_input(const std::string& text) {
#if KINOATLAS_FUZZ_TARGET == 1
  parse_model(text, "fuzz_model.yaml");
#elif KINOATLAS_FUZZ_TARGET == 2
  // Relative model paths resolve against problems/, as for the shipped files.
  parse_problem(text, "fuzz_problem.yaml", KINOATLAS_SOURCE_DIR "/problems");
#else
  static const Problem problem = load_problem(KINOATLAS_SOURCE_DIR "/problems/pendulum_swing_up.yaml");
  const TrajectoryFile file = parse_trajectory_file(text, "fuzz_trajectory.json");
  const Trajectory& t = file.trajectory;
  // A short motion is also checked: the verdict path sees hostile numbers too.
  if (!t.samples.empty() && t.samples.size() <= 200 && t.samples.back().t - t.samples.front().t <= 2.0)
    check_trajectory(problem, t);
#endif
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    read_input(std::string(reinterpret_cast<const char*>(data), size));
  } catch (const InputError&) {
    // the expected answer to bad input
  }
  return 0;
}
