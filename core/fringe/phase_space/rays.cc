#include "fringe/phase_space/rays.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <string>

#include "fringe/base/format.h"

namespace fringe {

void RayBatch::Reserve(std::size_t n) {
  for (auto* v : {&x, &y, &dir_x, &dir_y, &wavelength, &weight}) v->reserve(n);
}

RayBatch RayBatch::Slice(std::size_t begin, std::size_t end) const {
  RayBatch b;
  for (auto [from, to] : {std::pair{&x, &b.x},
                          {&y, &b.y},
                          {&dir_x, &b.dir_x},
                          {&dir_y, &b.dir_y},
                          {&wavelength, &b.wavelength},
                          {&weight, &b.weight}}) {
    to->assign(from->begin() + static_cast<std::ptrdiff_t>(begin),
               from->begin() + static_cast<std::ptrdiff_t>(end));
  }
  return b;
}

void RayBatch::Append(const RayBatch& o) {
  x.insert(x.end(), o.x.begin(), o.x.end());
  y.insert(y.end(), o.y.begin(), o.y.end());
  dir_x.insert(dir_x.end(), o.dir_x.begin(), o.dir_x.end());
  dir_y.insert(dir_y.end(), o.dir_y.begin(), o.dir_y.end());
  wavelength.insert(wavelength.end(), o.wavelength.begin(), o.wavelength.end());
  weight.insert(weight.end(), o.weight.begin(), o.weight.end());
}

namespace {
std::uint64_t SplitMix64(std::uint64_t z);
}  // namespace

double HashUniform(std::uint64_t seed, std::uint64_t index) {
  return static_cast<double>(SplitMix64(seed ^ SplitMix64(index)) >> 11) * 0x1.0p-53;
}

namespace {

void Push(RayBatch* b, double x, double dir, double lambda, double weight) {
  b->x.push_back(x);
  b->y.push_back(0);
  b->dir_x.push_back(dir);
  b->dir_y.push_back(0);
  b->wavelength.push_back(lambda);
  b->weight.push_back(weight);
}

std::uint64_t SplitMix64(std::uint64_t z) {
  z += 0x9e3779b97f4a7c15ULL;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

double Uniform01(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

// Where a ray of direction cosine d from x lands after straight travel z.
double Landing(double x, double d, double z) { return x + z * d / std::sqrt(1 - d * d); }

}  // namespace

RaySampler::RaySampler(const PhaseSpace2D& w, double wavelength, double u_offset,
                       double order_distance)
    : w_(&w), wavelength_(wavelength), u_offset_(u_offset) {
  const double cell = w.x.pitch * w.u.pitch;
  double peak = 0;
  for (double v : w.values) peak = std::max(peak, std::abs(v));
  const double floor = 1e-12 * peak;
  std::vector<std::pair<double, std::size_t>> keyed;
  for (int ix = 0; ix < w.x.n; ++ix) {
    for (int ku = 0; ku < w.u.n; ++ku) {
      const double v = w.at(ix, ku), dir = wavelength * (w.u.at(ku) + u_offset);
      if (std::abs(v) <= floor || std::abs(dir) >= 1) continue;
      keyed.emplace_back(Landing(w.x.at(ix), dir, order_distance),
                         static_cast<std::size_t>(ix) * w.u.n + ku);
    }
  }
  std::stable_sort(keyed.begin(), keyed.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  live_.reserve(keyed.size());
  cumulative_.reserve(keyed.size());
  for (const auto& [key, i] : keyed) {
    live_.push_back(i);
    total_abs_ += std::abs(w.values[i]) * cell;
    total_ += w.values[i] * cell;
    cumulative_.push_back(total_abs_);
  }
}

void RaySampler::Draw(std::int64_t count, std::uint64_t seed, double scale, RayBatch* out,
                      std::int64_t begin, std::int64_t end) const {
  if (end == 0) end = count;
  end = std::min(end, count);
  if (count <= 0 || begin >= end || live_.empty()) return;
  const PhaseSpace2D& w = *w_;
  const double share = total_abs_ / static_cast<double>(count);
  const double offset = HashUniform(seed, ~std::uint64_t{0});
  out->Reserve(out->size() + static_cast<std::size_t>(end - begin));
  auto at =
      static_cast<std::size_t>(std::upper_bound(cumulative_.begin(), cumulative_.end(),
                                                (static_cast<double>(begin) + offset) * share) -
                               cumulative_.begin());
  at = std::min(at, live_.size() - 1);
  for (std::int64_t r = begin; r < end; ++r) {
    const double target = (static_cast<double>(r) + offset) * share;
    while (at + 1 < live_.size() && cumulative_[at] <= target) ++at;
    const std::size_t i = live_[at];
    const int ix = static_cast<int>(i / w.u.n), ku = static_cast<int>(i % w.u.n);
    // Where the target falls in the cell's share of the cumulative |W| is
    // where the ray sits in the cell (the inverse of W's piecewise-constant
    // distribution): a cell's rays spread evenly over it, none at random.
    const double before = at > 0 ? cumulative_[at - 1] : 0.0;
    const double mass = cumulative_[at] - before;
    const double frac = mass > 0 ? std::clamp((target - before) / mass, 0.0, 1.0) : 0.5;
    const double dir = wavelength_ * (w.u.at(ku) + u_offset_);
    Push(out, w.x.at(ix) + (frac - 0.5) * w.x.pitch, dir, wavelength_,
         std::copysign(share, w.values[i]) * scale);
  }
}

void RaySampler::DrawEvery(double scale, RayBatch* out) const {
  const PhaseSpace2D& w = *w_;
  const double cell = w.x.pitch * w.u.pitch;
  out->Reserve(out->size() + live_.size());
  for (std::size_t i : live_) {
    const int ix = static_cast<int>(i / w.u.n), ku = static_cast<int>(i % w.u.n);
    Push(out, w.x.at(ix), wavelength_ * (w.u.at(ku) + u_offset_), wavelength_,
         w.values[i] * cell * scale);
  }
}

StatusOr<RayBatch> SampleRays(const PhaseSpace2D& w, double wavelength, double u_offset,
                              const RaySamplingOptions& options) {
  if (!std::isfinite(wavelength) || wavelength <= 0) {
    return InvalidArgumentError("wavelength must be > 0, got " + FormatNumber(wavelength));
  }
  if (options.count < 0 || options.count > (std::int64_t{1} << 32)) {
    return InvalidArgumentError("rays.count must be 0..4294967296, got " +
                                std::to_string(options.count));
  }
  RayBatch out;
  const RaySampler sampler(w, wavelength, u_offset, options.order_distance);
  if (options.count == 0) {
    sampler.DrawEvery(1.0, &out);
  } else {
    sampler.Draw(options.count, options.seed, 1.0, &out);
  }
  return out;
}

std::vector<double> BinRays(const RayBatch& rays, double z, const Grid1D& sensor,
                            RayMapping mapping) {
  std::vector<double> out(static_cast<std::size_t>(sensor.n), 0.0);
  const double lo = sensor.first() - 0.5 * sensor.pitch;
  for (std::size_t i = 0; i < rays.size(); ++i) {
    const double d = rays.dir_x[i];
    const double x = mapping == RayMapping::kExact ? Landing(rays.x[i], d, z) : rays.x[i] + z * d;
    const double pos = (x - lo) / sensor.pitch;
    if (pos < 0 || pos >= sensor.n) continue;
    out[static_cast<std::size_t>(pos)] += rays.weight[i];
  }
  for (double& v : out) v /= sensor.pitch;
  return out;
}

std::vector<double> BinRays2D(const RayBatch& rays, double z, const Grid1D& sensor_x,
                              const Grid1D& sensor_y) {
  std::vector<double> out(static_cast<std::size_t>(sensor_x.n) * sensor_y.n, 0.0);
  const double left = sensor_x.first() - 0.5 * sensor_x.pitch;
  const double top = sensor_y.last() + 0.5 * sensor_y.pitch;
  for (std::size_t i = 0; i < rays.size(); ++i) {
    const double dz = std::sqrt(1 - rays.dir_x[i] * rays.dir_x[i] - rays.dir_y[i] * rays.dir_y[i]);
    if (!(dz > 0)) continue;  // evanescent: never lands
    const double col = (rays.x[i] + z * rays.dir_x[i] / dz - left) / sensor_x.pitch;
    const double row = (top - rays.y[i] - z * rays.dir_y[i] / dz) / sensor_y.pitch;
    if (col < 0 || col >= sensor_x.n || row < 0 || row >= sensor_y.n) continue;
    out[static_cast<std::size_t>(row) * sensor_x.n + static_cast<std::size_t>(col)] +=
        rays.weight[i];
  }
  for (double& v : out) v /= sensor_x.pitch * sensor_y.pitch;
  return out;
}

namespace {

// The rays of one factor grouped by the sensor column (row) they land in:
// group 0 before the sensor, n + 1 after it.
std::vector<std::vector<std::size_t>> GroupByLanding(const RayBatch& rays, double z,
                                                     const Grid1D& sensor) {
  std::vector<std::vector<std::size_t>> groups(static_cast<std::size_t>(sensor.n) + 2);
  const double lo = sensor.first() - 0.5 * sensor.pitch;
  for (std::size_t i = 0; i < rays.size(); ++i) {
    const double pos = (Landing(rays.x[i], rays.dir_x[i], z) - lo) / sensor.pitch;
    const double g =
        std::isfinite(pos) ? std::clamp(std::floor(pos) + 1, 0.0, sensor.n + 1.0) : 0.0;
    groups[static_cast<std::size_t>(g)].push_back(i);
  }
  return groups;
}

}  // namespace

RayBatch PairRays(const RayBatch& rx, const RayBatch& ry, double z, const Grid1D& sensor_x,
                  const Grid1D& sensor_y, std::uint64_t seed) {
  const std::size_t n = rx.size();
  RayBatch out;
  if (n == 0 || ry.size() != n) return out;
  const auto gx = GroupByLanding(rx, z, sensor_x), gy = GroupByLanding(ry, z, sensor_y);
  std::mt19937_64 rng(seed);
  // A pixel's k-th pair takes its x and y rays at the k-th point of the R2
  // sequence (Roberts: steps 1/phi2 and 1/phi2^2, phi2 the plastic number)
  // from seeded offsets: any run of pairs covers the pixel's x rays times
  // its y rays evenly (their positions and their signs), where one step for
  // both would put the pairs on a line.
  constexpr double kStepX = 0.7548776662466927, kStepY = 0.5698402909980532;
  auto pick = [](const std::vector<std::size_t>& group, double phase) {
    return group[std::min(group.size() - 1,
                          static_cast<std::size_t>(phase * static_cast<double>(group.size())))];
  };
  out.Reserve(n);
  const double scale = static_cast<double>(n);
  // Systematic rounding of |Ga| |Gb| / n in integers (the products sum to
  // n^2 <= 2^64 for n <= 2^32): the counts sum to n exactly.
  const auto total = static_cast<unsigned long long>(n);
  unsigned long long cumulative = rng() % total;
  for (std::size_t a = 0; a < gx.size(); ++a) {
    if (gx[a].empty()) continue;
    for (std::size_t b = 0; b < gy.size(); ++b) {
      if (gy[b].empty()) continue;
      const unsigned long long before = cumulative / total;
      cumulative += static_cast<unsigned long long>(gx[a].size()) * gy[b].size();
      const auto count = static_cast<long long>(cumulative / total - before);
      double px = Uniform01(rng), py = Uniform01(rng);
      for (long long k = 0; k < count; ++k) {
        px += kStepX;
        py += kStepY;
        px -= std::floor(px);
        py -= std::floor(py);
        const std::size_t i = pick(gx[a], px), j = pick(gy[b], py);
        // Each factor's direction propagates, but not always the pair's:
        // those rays are evanescent (they carry no power to a sensor).
        if (rx.dir_x[i] * rx.dir_x[i] + ry.dir_x[j] * ry.dir_x[j] >= 1) continue;
        out.x.push_back(rx.x[i]);
        out.dir_x.push_back(rx.dir_x[i]);
        out.y.push_back(ry.x[j]);
        out.dir_y.push_back(ry.dir_x[j]);
        out.wavelength.push_back(rx.wavelength[i]);
        out.weight.push_back(rx.weight[i] * ry.weight[j] * scale);
      }
    }
  }
  return out;
}

}  // namespace fringe
