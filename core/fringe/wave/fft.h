// FFTW behind a small, thread-safe plan cache.
//
// Plans are made once per (shape, direction) and reused: planning is
// serialised by a mutex (the FFTW planner is not thread-safe), execution is
// concurrent (fftw_execute_dft on new arrays is thread-safe). Arrays passed to
// Execute must be 64-byte aligned (AlignedVector guarantees it); plans are
// made for that alignment.
#pragma once

#include <cstdint>
#include <string>

#include "fringe/base/aligned.h"
#include "fringe/base/status.h"

namespace fringe {

enum class FftDirection { kForward, kBackward };  // exp(-i...) / exp(+i...), unnormalised

// kAuto measures (FFTW_MEASURE) plans of up to 2^13 elements and estimates
// larger ones, whose measuring can take a second or more per size.
enum class FftEffort { kAuto, kEstimate, kMeasure };

// Effort for plans made from now on (default kAuto). Existing plans stay.
void SetFftPlanningEffort(FftEffort effort);

class FftPlan {
 public:
  // A cached plan for an unnormalised complex DFT of length n (1D) or of an
  // ny-by-nx row-major array (2D, x fastest). Thread-safe; the reference stays
  // valid for the life of the program.
  static const FftPlan& Get1D(int n, FftDirection dir);
  // threads > 1 makes a multithreaded plan (FFTW's threads library);
  // threads <= 0 means all hardware threads.
  static const FftPlan& Get2D(int nx, int ny, FftDirection dir, int threads = 1);

  // In place. REQUIRES: data is 64-byte aligned and holds the plan's size.
  void Execute(Complex* data) const;
  // Out of place. REQUIRES: in != out, both aligned.
  void Execute(const Complex* in, Complex* out) const;

  std::int64_t size() const { return size_; }

  FftPlan(void* in_place, void* out_of_place, std::int64_t size)
      : in_place_(in_place), out_of_place_(out_of_place), size_(size) {}

 private:
  void* in_place_;      // fftw_plan
  void* out_of_place_;  // fftw_plan
  std::int64_t size_;
};

// Number of plans made so far (for tests of reuse).
std::int64_t FftPlansCreated();

// FFTW's accumulated wisdom (what measuring each size found), so that a
// restarted server does not measure its sizes again. Load: false if the file
// is absent, INVALID_ARGUMENT if it is not FFTW wisdom. Save writes to a
// temporary name and renames.
StatusOr<bool> LoadFftWisdom(const std::string& path);
Status SaveFftWisdom(const std::string& path);

}  // namespace fringe
