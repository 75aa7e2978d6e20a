#include "fringe/wave/ray_matrix.h"

#include <cmath>
#include <mutex>
#include <numbers>

#include "fringe/base/format.h"
#include "fringe/base/parallel.h"
#include "fringe/planning/sampling.h"
#include "fringe/wave/fft.h"
#include "fringe/wave/propagation_internal.h"

namespace fringe {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kMaxLength = 1e3;  // m, any element's length or focal length

Status CheckLength(double v, const std::string& field, bool allow_zero) {
  if (!std::isfinite(v) || (!allow_zero && v == 0) || (allow_zero && v < 0) ||
      std::abs(v) > kMaxLength) {
    return InvalidArgumentError(field + (allow_zero ? " must be >= 0" : " must be non-zero") +
                                " and within 1e3 m, got " + FormatNumber(v));
  }
  return OkStatus();
}

}  // namespace

RayMatrix Then(const RayMatrix& e, const RayMatrix& l) {
  return {l.a * e.a + l.b * e.c, l.a * e.b + l.b * e.d, l.c * e.a + l.d * e.c,
          l.c * e.b + l.d * e.d};
}

RayMatrix FreeSpaceMatrix(double z) { return {1, z, 0, 1}; }
RayMatrix ThinLensMatrix(double f) { return {1, 0, -1 / f, 1}; }

RayMatrix GrinMatrix(double length, double pitch) {
  const double g = 2 * kPi / pitch, phi = g * length;
  return {std::cos(phi), std::sin(phi) / g, -g * std::sin(phi), std::cos(phi)};
}

StatusOr<RayMatrix> SystemMatrix(const std::vector<ElementDesc>& elements, double distance) {
  RayMatrix m;
  for (std::size_t i = 0; i < elements.size(); ++i) {
    const std::string at = "elements[" + std::to_string(i) + "].";
    if (const auto* p = std::get_if<PropagateElement>(&elements[i])) {
      FRINGE_RETURN_IF_ERROR(CheckLength(p->distance, at + "propagate.distance", true));
      m = Then(m, FreeSpaceMatrix(p->distance));
    } else if (const auto* lens = std::get_if<LensElement>(&elements[i])) {
      FRINGE_RETURN_IF_ERROR(CheckLength(lens->focal_length, at + "lens.focalLength", false));
      m = Then(m, ThinLensMatrix(lens->focal_length));
    } else {
      const auto& grin = std::get<GrinElement>(elements[i]);
      FRINGE_RETURN_IF_ERROR(CheckLength(grin.length, at + "grin.length", true));
      if (!std::isfinite(grin.pitch) || grin.pitch <= 0 || grin.pitch > kMaxLength) {
        return InvalidArgumentError(at + "grin.pitch must be > 0 and within 1e3 m, got " +
                                    FormatNumber(grin.pitch));
      }
      m = Then(m, GrinMatrix(grin.length, grin.pitch));
    }
  }
  if (!std::isfinite(distance) || distance <= 0 || distance > kMaxLength) {
    return InvalidArgumentError("distance must be > 0 and within 1e3 m, got " +
                                FormatNumber(distance));
  }
  m = Then(m, FreeSpaceMatrix(distance));
  // An imaging system's b is 0 up to the rounding of its lengths (3f, a lens
  // f, then 1.5f gave b = -2.8e-17 m): snap it, so that every test of an
  // image agrees (the grids had been sized for a chirp of 1e15 samples).
  double scale = distance;
  for (const ElementDesc& e : elements) {
    if (const auto* p = std::get_if<PropagateElement>(&e)) scale += p->distance;
    if (const auto* lens = std::get_if<LensElement>(&e)) scale += std::abs(lens->focal_length);
    if (const auto* grin = std::get_if<GrinElement>(&e)) scale += grin->length + grin->pitch;
  }
  if (std::abs(m.b) < 1e-12 * scale) m.b = 0;
  return m;
}

StatusOr<FreeSpaceEquivalent> EquivalentFreeSpace(const RayMatrix& m) {
  if (!std::isfinite(m.b) || m.b == 0) {
    return InvalidArgumentError(
        "the elements image the grating onto the sensor (ray matrix b = 0): there is no free "
        "space to project its phase space over; use FRESNEL");
  }
  return FreeSpaceEquivalent{std::abs(m.b), (1 - m.a) / m.b, m.b < 0};
}

ScaledGrid DivideGrid(const Grid1D& s, double scale) {
  const double pitch = s.pitch / std::abs(scale);
  if (scale > 0) return {Grid1D{s.n, pitch, s.origin / scale}, false};
  return {Grid1D{s.n, pitch, s.last() / scale}, true};
}

StatusOr<Propagated1D> PropagateCollins(const Field1D& input, const RayMatrix& m, double lambda,
                                        const Grid1D& sensor, const PropagationOptions& options) {
  FRINGE_RETURN_IF_ERROR(internal::ValidateRequest(input.grid, 1.0, lambda, sensor));
  Propagated1D out;
  out.sampling.window_x = input.grid.n;
  const internal::Span support = internal::SupportOf(input);
  const double half = support.empty() ? 0 : std::max(std::abs(support.lo), std::abs(support.hi));
  const double pitch = input.grid.pitch;
  // An image (b = 0 within a hundredth of a pitch's worth of chirp): U(x / a).
  if (std::abs(m.b) * lambda < 1e-2 * pitch * pitch) {
    out.sampling.form = "image (trigonometric interpolation)";
    const int size = NextFftSize(2 * input.grid.n);
    const Grid1D window{size, pitch, input.grid.origin};
    AlignedVector<Complex> spectrum(static_cast<std::size_t>(size), Complex(0));
    for (int k = 0; k < input.grid.n; ++k) spectrum[static_cast<std::size_t>(k)] = input[k];
    FftPlan::Get1D(size, FftDirection::kForward).Execute(spectrum.data());
    const ScaledGrid at = DivideGrid(sensor, m.a);
    const Field1D u = internal::InverseToSensor(spectrum, window, at.grid, options.threads);
    out.field = Field1D(sensor);
    // The image is geometric: a point whose preimage x / a lies off the
    // input's grid is dark (the interpolant is periodic over the window,
    // and had laid copies of the grating there).
    const double lo = input.grid.first() - 0.5 * pitch, hi = input.grid.last() + 0.5 * pitch;
    for (int j = 0; j < sensor.n; ++j) {
      const double x = sensor.at(j), from = x / m.a;
      if (from < lo || from > hi) continue;
      out.field[j] = u[at.reversed ? sensor.n - 1 - j : j] *
                     std::polar(1 / std::sqrt(std::abs(m.a)), kPi * m.c * x * x / (lambda * m.a));
    }
    return out;
  }
  out.sampling.form = "Collins integral (chirp-z)";
  const double scale = lambda * m.b;
  // The input chirp's local frequency a x / (lambda b) must stay below 1 / (2 pitch).
  const double chirp = std::abs(m.a) * half / std::abs(scale);
  out.sampling.max_direction_sine = std::min(1.0, lambda * chirp);
  if (chirp > 0.5 / pitch) {
    out.warnings.push_back({WarningCode::kUndersampled,
                            "the system's input chirp reaches " + FormatNumber(chirp) +
                                " 1/m, beyond the pitch's " + FormatNumber(0.5 / pitch) +
                                " 1/m: the sensor is too close to an image plane "
                                "for this sampling; raise samplingFactor or change distance"});
  }
  Field1D g = input;
  for (int k = 0; k < g.grid.n; ++k) {
    const double x = g.grid.at(k);
    g[k] *= std::polar(1.0, kPi * m.a * x * x / scale);
  }
  out.field = internal::DirectSumToSensor(g, sensor, scale);
  const Complex norm = 1.0 / std::sqrt(Complex(0, scale));
  // The sampled integral is periodic in x' over lambda |b| / pitch: past
  // half of that from the axis it holds copies of the light, not light
  // (near an image, where lambda |b| is small, a coarse grid had laid
  // ghosts over a 2 mm sensor, 43x its true intensity, silently). Dark
  // there; where the light itself would reach past it, UNDERSAMPLED.
  const double window = 0.5 * std::abs(scale) / pitch;
  const double lit = std::abs(m.a) * half;  // where the grating's geometric image lands
  for (int j = 0; j < sensor.n; ++j) {
    const double x = sensor.at(j);
    if (std::abs(x) > window) {
      out.field[j] = 0;
      continue;
    }
    out.field[j] *= norm * std::polar(1.0, kPi * m.d * x * x / scale);
  }
  if (lit > window && std::max(std::abs(sensor.first()), std::abs(sensor.last())) > window) {
    out.warnings.push_back(
        {WarningCode::kUndersampled,
         "the system's integral at this grating pitch holds the sensor only within " +
             FormatNumber(window, 2) + " m of the axis, short of the grating's image (" +
             FormatNumber(lit, 2) +
             " m): refine the grating grid (samplingFactor) or move the "
             "sensor from the image plane"});
  }
  return out;
}

StatusOr<Propagated2D> PropagateCollins(const Field2D& input, const RayMatrix& m, double lambda,
                                        const Grid2D& sensor, const PropagationOptions& options) {
  FRINGE_RETURN_IF_ERROR(internal::ValidateRequest(input.grid.x, 1.0, lambda, sensor.x));
  FRINGE_RETURN_IF_ERROR(internal::ValidateRequest(input.grid.y, 1.0, lambda, sensor.y));
  // The axis first whose pass leaves the smaller field between them.
  const std::int64_t rows_first = static_cast<std::int64_t>(sensor.x.n) * input.grid.y.n;
  const std::int64_t columns_first = static_cast<std::int64_t>(input.grid.x.n) * sensor.y.n;
  const bool rows = rows_first <= columns_first;
  if (std::min(rows_first, columns_first) > options.max_window_samples) {
    return ResourceExhaustedError("the 2D Collins integral's field between its passes needs " +
                                  std::to_string(std::min(rows_first, columns_first)) +
                                  " samples, over the limit of " +
                                  std::to_string(options.max_window_samples) +
                                  " (max-window-samples): fewer pixels or a smaller grating");
  }
  Propagated2D out;
  std::mutex merge;  // the first error
  Status failed = OkStatus();
  // Each line's sampling and warnings, merged in line order afterwards
  // (the same whatever the threads).
  std::vector<Propagated1D> first_lines, second_lines;
  // Every line of `from` along one axis to `to`: line k of `from` is
  // from.at(i, k) (along x) or from.at(k, i) (along y).
  auto lines = [&](const Field2D& from, bool along_x, const Grid1D& to, Field2D* into,
                   std::vector<Propagated1D>* done) {
    const Grid1D along = along_x ? from.grid.x : from.grid.y;
    const int count = along_x ? from.grid.y.n : from.grid.x.n;
    done->assign(static_cast<std::size_t>(count), Propagated1D{});
    ParallelFor(count, options.threads, [&](int b, int e) {
      PropagationOptions one = options;
      one.threads = 1;
      Field1D line(along);
      for (int k = b; k < e; ++k) {
        bool zero = true;
        for (int i = 0; i < along.n; ++i) {
          line[i] = along_x ? from.at(i, k) : from.at(k, i);
          zero = zero && line[i] == Complex(0);
        }
        if (zero) continue;
        StatusOr<Propagated1D> r = PropagateCollins(line, m, lambda, to, one);
        if (!r.ok()) {
          const std::lock_guard<std::mutex> lock(merge);
          if (failed.ok()) failed = r.status();
          return;
        }
        for (int j = 0; j < to.n; ++j) (along_x ? into->at(j, k) : into->at(k, j)) = r->field[j];
        r->field = Field1D();
        (*done)[static_cast<std::size_t>(k)] = std::move(*r);
      }
    });
  };
  Field2D mid(rows ? Grid2D{sensor.x, input.grid.y} : Grid2D{input.grid.x, sensor.y});
  lines(input, rows, rows ? sensor.x : sensor.y, &mid, &first_lines);
  FRINGE_RETURN_IF_ERROR(failed);
  out.field = Field2D(sensor);
  lines(mid, !rows, rows ? sensor.y : sensor.x, &out.field, &second_lines);
  FRINGE_RETURN_IF_ERROR(failed);
  for (std::vector<Propagated1D>* pass : {&first_lines, &second_lines}) {
    for (Propagated1D& r : *pass) {
      if (r.sampling.form.empty()) continue;  // a line of zeros
      if (out.sampling.form.empty()) out.sampling = r.sampling;
      out.sampling.max_direction_sine =
          std::max(out.sampling.max_direction_sine, r.sampling.max_direction_sine);
      MergeWarnings(std::move(r.warnings), &out.warnings);
    }
  }
  out.sampling.form += rows ? ", rows then columns" : ", columns then rows";
  out.sampling.window_x = input.grid.x.n;
  out.sampling.window_y = input.grid.y.n;
  return out;
}

}  // namespace fringe
