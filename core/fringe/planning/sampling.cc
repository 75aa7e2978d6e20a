#include "fringe/planning/sampling.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "fringe/base/format.h"
#include "fringe/phase_space/wdf_projection.h"
#include "fringe/wave/ray_matrix.h"

namespace fringe {
namespace {

bool Smooth(int n) {
  for (int p : {2, 3, 5, 7}) {
    while (n % p == 0) n /= p;
  }
  return n == 1;
}

Status CheckPositive(double v, const char* what) {
  if (!std::isfinite(v) || v <= 0) {
    return InvalidArgumentError(std::string(what) + " must be finite and > 0, got " +
                                FormatNumber(v));
  }
  return OkStatus();
}

Status CheckSize(double n, int max_samples) {
  if (!(n <= max_samples)) {
    return ResourceExhaustedError("WDF grid needs " + FormatNumber(n) + " samples, limit " +
                                  std::to_string(max_samples));
  }
  return OkStatus();
}

}  // namespace

int NextFftSize(int n) {
  if (n < 1) return 1;
  while (!Smooth(n)) ++n;
  return n;
}

StatusOr<Grid1D> ChooseWdfGrid(double half_width, double u_band, int max_samples, int guard,
                               int min_samples) {
  FRINGE_RETURN_IF_ERROR(CheckPositive(half_width, "support half-width"));
  FRINGE_RETURN_IF_ERROR(CheckPositive(u_band, "frequency band"));
  const double max_pitch = 1.0 / (4.0 * u_band);
  const double cells =
      std::max(2.0 * half_width / max_pitch + 2.0 * guard + 1, double(min_samples));
  FRINGE_RETURN_IF_ERROR(CheckSize(cells, max_samples));
  const int n = NextFftSize(static_cast<int>(std::ceil(cells)));
  FRINGE_RETURN_IF_ERROR(CheckSize(n, max_samples));
  // Keep the pitch at its bound; the extra samples are padding.
  return Grid1D::Centered(n, max_pitch);
}

int WdfSamplesForShear(double pitch, double wavelength, double distance) {
  const double n = std::ceil(wavelength * distance / (2 * pitch * pitch));
  return n > 1e9 ? 1000000000 : static_cast<int>(n);
}

StatusOr<Grid1D> ChooseRenderGrid(double half, const Grid1D& sensor, double distance,
                                  double extra_sine, double lambda_min, double lambda_max,
                                  double u_floor, bool for_wdf, int max_samples,
                                  double sampling_factor) {
  if (!std::isfinite(half)) {
    return InvalidArgumentError(
        "grating must have a finite width along each rendered axis (set width/height)");
  }
  const double lo = sensor.first() - 0.5 * sensor.pitch, hi = sensor.last() + 0.5 * sensor.pitch;
  const double a =
      std::max(std::abs(hi + half), std::abs(lo - half));  // the largest lateral offset
  const double sine = std::min(1.0, a / std::hypot(a, distance) + std::abs(extra_sine));
  const double u_band = sampling_factor * std::max(1.5 * sine / lambda_min, u_floor);
  const int shear = for_wdf ? WdfSamplesForShear(1 / (4 * u_band), lambda_max, distance) : 0;
  return ChooseWdfGrid(half, u_band, max_samples, 8, shear);
}

StatusOr<Grid1D> ChooseSystemGrid(double half, const Grid1D& sensor, const RayMatrix& m,
                                  double extra_sine, double lambda_min, double u_floor,
                                  bool for_collins, int max_samples, double sampling_factor) {
  if (!std::isfinite(half)) {
    return InvalidArgumentError(
        "grating must have a finite width along each rendered axis (set width/height)");
  }
  const double reach =
      std::max(std::abs(sensor.first()), std::abs(sensor.last())) + 0.5 * sensor.pitch;
  const double b = std::abs(m.b) * lambda_min;
  const double landing = b > 0 ? (reach + std::abs(m.a) * half) / b : HUGE_VAL;
  // The field on the sensor varies at u' = (c x + d lambda u) / lambda; the
  // sensor resolves |u'| <= 1 / (2 pitch).
  const double resolved =
      m.d != 0 ? (0.5 / sensor.pitch + std::abs(m.c) * half / lambda_min) / std::abs(m.d)
               : HUGE_VAL;
  double u_band = 1.5 * std::min({landing, resolved, 1 / lambda_min});
  // Where PropagateCollins takes the system as an image (b lambda below a
  // hundredth of the squared pitch) neither rule below applies (a distance
  // typed to 6 digits, b = -2e-8 m, must still be an image).
  const double image_pitch =
      1 / (4 * sampling_factor * std::max(u_band + std::abs(extra_sine) / lambda_min, u_floor));
  double ghost_band = 0;
  if (for_collins && b > 0 && b >= 1e-2 * image_pitch * image_pitch) {
    // The input chirp a x^2 / (lambda b) must be sampled.
    u_band = std::max(u_band, 0.6 * std::abs(m.a) * half / b);
    // The sampled integral repeats at the sensor every lambda |b| / pitch
    // (PropagateCollins darkens past half of it): that period must hold
    // about three times where the light lands, the grating's image |a| half
    // spread over |b| by three times its own band, or copies of it fold in
    // (near an image a pitch set by the pixels alone had laid ghosts 43x the
    // light over a 2 mm sensor). It keeps copies out rather than refining,
    // so samplingFactor does not scale it.
    const double lands =
        std::abs(m.a) * half + b * std::max(3 * u_floor, std::abs(extra_sine) / lambda_min);
    ghost_band = 0.75 * std::min(lands, reach + std::abs(m.a) * half) / b;
  }
  u_band = std::max(sampling_factor * std::max(u_band + std::abs(extra_sine) / lambda_min, u_floor),
                    ghost_band);
  return ChooseWdfGrid(half, u_band, max_samples, 8, 0);
}

WdfColumns ChooseWdfColumns(const Grid1D& grid, double distance, double target_lo, double target_hi,
                            double lambda_min, double lambda_max, double sine_lo, double sine_hi,
                            bool exact_map) {
  const double dx = grid.pitch, z = distance;
  WdfColumns c;
  c.lag_size = NextFftSize(std::max(grid.n, WdfSamplesForShear(dx, lambda_max, z)));
  const double du = 1.0 / (2.0 * c.lag_size * dx);
  // The shifts that bring some of the support onto the target (two pitches
  // of margin, as the projection allows), and the directions that make them.
  const double support_lo = grid.first() - 0.5 * dx, support_hi = grid.last() + 0.5 * dx;
  const double s_lo = target_lo - 2 * dx - support_hi, s_hi = target_hi + 2 * dx - support_lo;
  const auto direction = [&](double s) {  // lambda u' for a shift s
    return exact_map ? s / std::hypot(s, z) : s / z;
  };
  const double d_lo = direction(s_lo), d_hi = direction(s_hi);
  // u = u' - sine / lambda, over both ends of the spectrum.
  double u_lo = HUGE_VAL, u_hi = -HUGE_VAL;
  for (double lambda : {lambda_min, lambda_max}) {
    u_lo = std::min(u_lo, (d_lo - sine_hi) / lambda);
    u_hi = std::max(u_hi, (d_hi - sine_lo) / lambda);
  }
  const int centre = c.lag_size / 2;
  const double k_lo = std::floor(u_lo / du) + centre - 1, k_hi = std::ceil(u_hi / du) + centre + 1;
  const int first = static_cast<int>(std::clamp(k_lo, 0.0, double(c.lag_size)));
  const int last = static_cast<int>(std::clamp(k_hi, -1.0, double(c.lag_size - 1)));
  c.first = first;
  c.count = std::max(0, last - first + 1);
  return c;
}

std::vector<WdfColumns> LadderWdfColumns(const WdfColumns& need) {
  // The ladder's rungs: 2^j and 3 2^(j-1), each at most 1.5x the last (and
  // FFT-friendly as lag counts).
  auto up = [](double v) {
    double p = std::exp2(std::floor(std::log2(v)));
    if (p >= v) return p;
    return 1.5 * p >= v ? 1.5 * p : 2 * p;
  };
  if (need.count <= 0 || need.lag_size > (1 << 29)) return {need};
  // The needed directions as a fraction f of the band's edge 1 / (4 dx)
  // (offset m / (lag_size / 2)), on the ladder too: the column range then
  // depends on the lags' rung and f's rung only.
  const double half = 0.5 * need.lag_size;
  const double f = std::max(std::abs(need.first - std::floor(half)),
                            std::abs(need.first + need.count - 1 - std::floor(half))) /
                   half;
  auto rung = [&](long long m2, double f2) {
    const long long c2 = m2 / 2;
    const long long k =
        std::max(8LL, static_cast<long long>(std::ceil(std::min(1.0, f2) * c2)) + 1);
    WdfColumns band;
    band.lag_size = static_cast<int>(m2);
    band.first = static_cast<int>(std::max(0LL, c2 - k));
    band.count = static_cast<int>(std::min(m2 - 1, c2 + k) - band.first + 1);
    return band;
  };
  // Computed: the first; accepted from a cache: the next rung or two up in
  // directions, and the next in lags (a nearer request's WDF).
  const double m = up(need.lag_size), fr = up(std::max(f, 1.0 / 1024));
  const double f1 = up(1.01 * fr), f2 = up(1.01 * f1), m1 = up(1.01 * m);
  std::vector<WdfColumns> out;
  for (double lags : {m, m1}) {
    for (double dirs : {fr, f1, f2}) {
      const WdfColumns band = rung(static_cast<long long>(lags), dirs);
      if (out.empty() || band.lag_size != out.back().lag_size || band.first != out.back().first)
        out.push_back(band);
    }
  }
  return out;
}

double WdfBandBytes(int n, int count) {
  return static_cast<double>(count) *
         (n * sizeof(double) +
          NextFftSize(n + 2 * ShearableWdf::kColumnPad) * 2.0 * sizeof(double));
}

StatusOr<Grid1D> ChoosePeriodicWdfGrid(double period, int periods, double u_band, int max_samples) {
  FRINGE_RETURN_IF_ERROR(CheckPositive(period, "period"));
  FRINGE_RETURN_IF_ERROR(CheckPositive(u_band, "frequency band"));
  if (periods < 1)
    return InvalidArgumentError("periods must be >= 1, got " + std::to_string(periods));
  const double extent = period * periods;
  const double min_n = extent * 4.0 * u_band;
  FRINGE_RETURN_IF_ERROR(CheckSize(min_n, max_samples));
  const int n = NextFftSize(static_cast<int>(std::ceil(min_n)));
  FRINGE_RETURN_IF_ERROR(CheckSize(n, max_samples));
  return Grid1D::Centered(n, extent / n);
}

}  // namespace fringe
