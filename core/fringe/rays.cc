#include "fringe/rays.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <string>

#include "fringe/format.h"

namespace fringe {

void RayBatch::Reserve(std::size_t n) {
  for (auto* v : {&x, &y, &dir_x, &dir_y, &wavelength, &weight}) v->reserve(n);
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

void Push(RayBatch* b, double x, double dir, double lambda, double weight) {
  b->x.push_back(x);
  b->y.push_back(0);
  b->dir_x.push_back(dir);
  b->dir_y.push_back(0);
  b->wavelength.push_back(lambda);
  b->weight.push_back(weight);
}

}  // namespace

StatusOr<RayBatch> SampleRays(const PhaseSpace2D& w, double wavelength, double u_offset,
                              const RaySamplingOptions& options) {
  if (!std::isfinite(wavelength) || wavelength <= 0) {
    return InvalidArgumentError("wavelength must be > 0, got " + FormatNumber(wavelength));
  }
  if (options.count < 0 || options.count > (std::int64_t{1} << 32)) {
    return InvalidArgumentError("rays.count must be 0..4294967296, got " +
                                std::to_string(options.count));
  }
  const double cell = w.x.pitch * w.u.pitch;
  double peak = 0, total_abs = 0;
  for (double v : w.values) {
    peak = std::max(peak, std::abs(v));
  }
  const double floor = 1e-12 * peak;
  // The samples that can be rays: propagating, above the floor.
  std::vector<std::size_t> live;
  std::vector<double> cumulative;
  for (int ix = 0; ix < w.x.n; ++ix) {
    for (int ku = 0; ku < w.u.n; ++ku) {
      const double v = w.at(ix, ku), dir = wavelength * (w.u.at(ku) + u_offset);
      if (std::abs(v) <= floor || std::abs(dir) >= 1) continue;
      live.push_back(static_cast<std::size_t>(ix) * w.u.n + ku);
      total_abs += std::abs(v) * cell;
      cumulative.push_back(total_abs);
    }
  }
  RayBatch out;
  auto emit = [&](std::size_t index, double weight) {
    const int ix = static_cast<int>(index / w.u.n), ku = static_cast<int>(index % w.u.n);
    Push(&out, w.x.at(ix), wavelength * (w.u.at(ku) + u_offset), wavelength, weight);
  };
  if (options.count == 0) {
    out.Reserve(live.size());
    for (std::size_t i : live) emit(i, w.values[i] * cell);
    return out;
  }
  if (live.empty()) return out;
  // Importance sampling by |W|: a portable generator (mt19937_64 is fully
  // specified) and our own uniform conversion, so a seed means one batch.
  std::mt19937_64 rng(options.seed);
  const double share = total_abs / static_cast<double>(options.count);
  out.Reserve(static_cast<std::size_t>(options.count));
  for (std::int64_t r = 0; r < options.count; ++r) {
    const double target = (static_cast<double>(rng() >> 11) * 0x1.0p-53) * total_abs;
    const auto it = std::upper_bound(cumulative.begin(), cumulative.end(), target);
    const std::size_t i = live[std::min<std::size_t>(
        static_cast<std::size_t>(it - cumulative.begin()), live.size() - 1)];
    // Spread uniformly over the sample's cell: rays then cover phase space
    // continuously (W piecewise constant), not a comb of grid points.
    const double jx = (static_cast<double>(rng() >> 11) * 0x1.0p-53 - 0.5) * w.x.pitch;
    const double ju = (static_cast<double>(rng() >> 11) * 0x1.0p-53 - 0.5) * w.u.pitch;
    const int ix = static_cast<int>(i / w.u.n), ku = static_cast<int>(i % w.u.n);
    const double dir = wavelength * (w.u.at(ku) + u_offset + ju);
    if (std::abs(dir) >= 1) {
      --r;  // the cell's edge is evanescent: draw again
      continue;
    }
    Push(&out, w.x.at(ix) + jx, dir, wavelength, std::copysign(share, w.values[i]));
  }
  return out;
}

std::vector<double> BinRays(const RayBatch& rays, double z, const Grid1D& sensor,
                            RayMapping mapping) {
  std::vector<double> out(static_cast<std::size_t>(sensor.n), 0.0);
  const double lo = sensor.first() - 0.5 * sensor.pitch;
  for (std::size_t i = 0; i < rays.size(); ++i) {
    const double d = rays.dir_x[i];
    const double x = rays.x[i] + z * (mapping == RayMapping::kExact ? d / std::sqrt(1 - d * d) : d);
    const double pos = (x - lo) / sensor.pitch;
    if (pos < 0 || pos >= sensor.n) continue;
    out[static_cast<std::size_t>(pos)] += rays.weight[i];
  }
  for (double& v : out) v /= sensor.pitch;
  return out;
}

}  // namespace fringe
