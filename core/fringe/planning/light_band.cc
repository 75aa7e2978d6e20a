#include "fringe/planning/light_band.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "fringe/planning/sampling.h"
#include "fringe/wave/fft.h"

namespace fringe {

LandingLight::LandingLight(const Field1D& f, double half_width, double distance, double wavelength,
                           double u_offset, const Grid1D& sensor, RayMapping mapping)
    : support_(2 * half_width) {
  // The spectrum at du = 1 / (4 n dx): four bins across 1 / support.
  const int n = f.grid.n, m = NextFftSize(4 * n);
  const double dx = f.grid.pitch;
  AlignedVector<Complex> a(static_cast<std::size_t>(m), Complex(0));
  std::copy(f.values.begin(), f.values.end(), a.begin());
  FftPlan::Get1D(m, FftDirection::kForward).Execute(a.data());
  du_ = 1.0 / (m * dx);
  u_first_ = -(m / 2) * du_ - 0.5 * du_;  // the lower edge of bin -m/2
  power_.resize(static_cast<std::size_t>(m));
  all_.resize(static_cast<std::size_t>(m));
  double sum = 0;
  for (int i = 0; i < m; ++i) {
    const int k = (i - m / 2 + m) % m;  // ascending u
    // |F|^2 dx^2 per unit u: sum(power du) = sum(|f|^2 dx) (Parseval).
    power_[static_cast<std::size_t>(i)] = std::norm(a[static_cast<std::size_t>(k)]) * dx * dx * du_;
    sum += power_[static_cast<std::size_t>(i)];
    all_[static_cast<std::size_t>(i)] = sum;
  }
  // A sensor point x sees the directions whose rays from the support land
  // on it: u from the lateral offsets x - half_width .. x + half_width.
  const auto direction = [&](double s) {
    const double sine = mapping == RayMapping::kExact ? s / std::hypot(s, distance) : s / distance;
    return sine / wavelength - u_offset;
  };
  box_lo_.resize(static_cast<std::size_t>(sensor.n));
  box_hi_.resize(static_cast<std::size_t>(sensor.n));
  for (int j = 0; j < sensor.n; ++j) {
    const double x = sensor.at(j);
    box_lo_[static_cast<std::size_t>(j)] = direction(x - half_width);
    box_hi_[static_cast<std::size_t>(j)] = direction(x + half_width);
  }
}

double LandingLight::PowerBelow(const std::vector<double>& cumulative, double u) const {
  const double at = (u - u_first_) / du_;  // bins below u, fractional
  if (at <= 0) return 0;
  const std::size_t whole = static_cast<std::size_t>(at);
  if (whole >= cumulative.size()) return cumulative.back();
  const double below = whole > 0 ? cumulative[whole - 1] : 0;
  return below + (at - static_cast<double>(whole)) * (cumulative[whole] - below);
}

double LandingLight::ErrorOutside(double band) const {
  if (!(support_ > 0) || power_.empty()) return HUGE_VAL;  // nothing known: nothing may go
  // The taper of BandLimitForWdf: amplitude weight w(u), 1 to 0.75 band,
  // raised cosine to 0 at band; the left-out power is (1 - w^2) of a bin's.
  std::vector<double> left(power_.size());
  double sum = 0;
  const double start = 0.75 * band;
  for (std::size_t i = 0; i < power_.size(); ++i) {
    const double u = std::abs(u_first_ + (static_cast<double>(i) + 0.5) * du_);
    double w = 1;
    if (u >= band) {
      w = 0;
    } else if (u > start) {
      w = 0.5 * (1 + std::cos(std::numbers::pi * (u - start) / (band - start)));
    }
    sum += power_[i] * (1 - w * w);
    left[i] = sum;
  }
  double error = 0, norm = 0;
  for (std::size_t j = 0; j < box_lo_.size(); ++j) {
    const double lo = std::min(box_lo_[j], box_hi_[j]), hi = std::max(box_lo_[j], box_hi_[j]);
    const double all = (PowerBelow(all_, hi) - PowerBelow(all_, lo)) / support_;
    const double out =
        std::clamp((PowerBelow(left, hi) - PowerBelow(left, lo)) / support_, 0.0, all);
    const double kept = all - out;
    const double e = out + 2 * std::sqrt(kept * out);
    error += e * e;
    norm += all * all;
  }
  return norm > 0 ? std::sqrt(error / norm) : 0;
}

LightBand ChooseLightBand(const std::vector<LandingLight>& lights, double band_max, double floor,
                          double budget) {
  if (lights.empty()) return {band_max, 0};
  auto worst = [&](double band) {
    double e = 0;
    for (const LandingLight& l : lights) e = std::max(e, l.ErrorOutside(band));
    return e;
  };
  LightBand best{band_max, worst(band_max)};
  for (int k = 1; k <= 6; ++k) {
    const double band = band_max / std::exp2(k);
    if (band < floor) break;
    const double e = worst(band);
    if (e > budget) break;
    best = {band, e};
  }
  return best;
}

}  // namespace fringe
