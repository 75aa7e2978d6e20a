#include "fringe/wave/fft.h"

#include <fftw3.h>

#include <algorithm>
#include <atomic>
#include <cassert>
#include <cstdio>
#include <map>
#include <memory>
#include <mutex>
#include <thread>
#include <tuple>

#include "fringe/base/parallel.h"

namespace fringe {
namespace {

std::mutex& PlannerMutex() {
  static std::mutex m;
  return m;
}

// FFTW's threads must be set up before any other call, wisdom included.
bool ThreadsReady() {
  static const bool ready = fftw_init_threads() != 0;
  return ready;
}

std::atomic<FftEffort> g_effort{FftEffort::kAuto};
constexpr std::int64_t kMeasureUpTo = 1 << 13;
constexpr double kPlanSecondsLimit = 0.02;  // per plan measured
std::atomic<std::int64_t> g_plans_created{0};

using Key = std::tuple<int, int, int, int>;  // nx, ny (0 for 1D), direction, threads

std::map<Key, std::unique_ptr<FftPlan>>& Cache() {
  static auto* cache = new std::map<Key, std::unique_ptr<FftPlan>>();
  return *cache;
}

const FftPlan& GetPlan(int nx, int ny, FftDirection dir, int threads) {
  std::lock_guard<std::mutex> lock(PlannerMutex());
  threads = ThreadsFor(threads);
  const Key key{nx, ny, static_cast<int>(dir), threads};
  auto it = Cache().find(key);
  if (it != Cache().end()) return *it->second;

  const std::int64_t size = static_cast<std::int64_t>(nx) * (ny > 0 ? ny : 1);
  // Scratch arrays for planning: FFTW_MEASURE overwrites them.
  AlignedVector<Complex> a(static_cast<std::size_t>(size)), b(static_cast<std::size_t>(size));
  auto* pa = reinterpret_cast<fftw_complex*>(a.data());
  auto* pb = reinterpret_cast<fftw_complex*>(b.data());
  const int sign = dir == FftDirection::kForward ? FFTW_FORWARD : FFTW_BACKWARD;
  const FftEffort effort = g_effort.load();
  const bool measure =
      effort == FftEffort::kMeasure || (effort == FftEffort::kAuto && size <= kMeasureUpTo);
  const unsigned flags = measure ? FFTW_MEASURE : FFTW_ESTIMATE;
  fftw_plan_with_nthreads(ThreadsReady() ? threads : 1);
  // A measured plan of a new size had cost 0.4-1.4 s (two plans a size; a
  // cold 1D WDF render meets ten sizes: 9.1 s against 0.5 s warm), for
  // transforms a few per cent faster than estimated ones: FFTW stops
  // measuring at this limit and keeps the best plan found so far.
  fftw_set_timelimit(kPlanSecondsLimit);
  fftw_plan in_place, out_of_place;
  if (ny == 0) {
    in_place = fftw_plan_dft_1d(nx, pa, pa, sign, flags);
    out_of_place = fftw_plan_dft_1d(nx, pa, pb, sign, flags);
  } else {
    in_place = fftw_plan_dft_2d(ny, nx, pa, pa, sign, flags);
    out_of_place = fftw_plan_dft_2d(ny, nx, pa, pb, sign, flags);
  }
  assert(in_place != nullptr && out_of_place != nullptr);
  g_plans_created += 2;
  auto plan = std::make_unique<FftPlan>(in_place, out_of_place, size);
  const FftPlan& ref = *plan;
  Cache().emplace(key, std::move(plan));
  return ref;
}

}  // namespace

void SetFftPlanningEffort(FftEffort effort) { g_effort = effort; }

const FftPlan& FftPlan::Get1D(int n, FftDirection dir) { return GetPlan(n, 0, dir, 1); }
const FftPlan& FftPlan::Get2D(int nx, int ny, FftDirection dir, int threads) {
  return GetPlan(nx, ny, dir, threads);
}

void FftPlan::Execute(Complex* data) const {
  auto* p = reinterpret_cast<fftw_complex*>(data);
  assert(fftw_alignment_of(reinterpret_cast<double*>(data)) == 0);
  fftw_execute_dft(static_cast<fftw_plan>(in_place_), p, p);
}

void FftPlan::Execute(const Complex* in, Complex* out) const {
  // FFTW's out-of-place complex plans do not write their input.
  auto* pi = reinterpret_cast<fftw_complex*>(const_cast<Complex*>(in));
  auto* po = reinterpret_cast<fftw_complex*>(out);
  fftw_execute_dft(static_cast<fftw_plan>(out_of_place_), pi, po);
}

std::int64_t FftPlansCreated() { return g_plans_created.load(); }

StatusOr<bool> LoadFftWisdom(const std::string& path) {
  std::lock_guard<std::mutex> lock(PlannerMutex());
  ThreadsReady();
  if (std::FILE* f = std::fopen(path.c_str(), "r")) {
    std::fclose(f);
  } else {
    return false;
  }
  if (fftw_import_wisdom_from_filename(path.c_str()) == 0) {
    return InvalidArgumentError(path + " is not FFTW wisdom");
  }
  return true;
}

Status SaveFftWisdom(const std::string& path) {
  std::lock_guard<std::mutex> lock(PlannerMutex());
  const std::string tmp = path + ".tmp";
  if (fftw_export_wisdom_to_filename(tmp.c_str()) == 0) {
    return InternalError("cannot write FFTW wisdom to " + tmp);
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::remove(tmp.c_str());
    return InternalError("cannot rename FFTW wisdom into " + path);
  }
  return OkStatus();
}

}  // namespace fringe
