// ctest runs every test of this binary in a process of its own
// (gtest_discover_tests), so each would measure its FFT sizes anew: FFTW's
// MEASURE takes 0.1-1 s a size on this machine (a 240-sample double slit's
// first WDF render: 5.9 s planning, 73 ms with estimated plans). The tests
// check results, not speed: they plan by estimate (the core's and the
// in-process servers' test binaries). Benchmarks and fringe-server keep
// measuring.
#include "fringe/wave/fft.h"

namespace {

const bool kEstimated = [] {
  fringe::SetFftPlanningEffort(fringe::FftEffort::kEstimate);
  return true;
}();

}  // namespace
