#include "fringe/ray_matrix.h"

#include <cmath>
#include <mutex>
#include <numbers>

#include "fringe/fft.h"
#include "fringe/format.h"
#include "fringe/parallel.h"
#include "fringe/propagation_internal.h"
#include "fringe/sampling.h"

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
  return Then(m, FreeSpaceMatrix(distance));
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
    for (int j = 0; j < sensor.n; ++j) {
      const double x = sensor.at(j);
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
                                "for this sampling; refine the grating grid or move the sensor"});
  }
  Field1D g = input;
  for (int k = 0; k < g.grid.n; ++k) {
    const double x = g.grid.at(k);
    g[k] *= std::polar(1.0, kPi * m.a * x * x / scale);
  }
  out.field = internal::DirectSumToSensor(g, sensor, scale);
  const Complex norm = 1.0 / std::sqrt(Complex(0, scale));
  for (int j = 0; j < sensor.n; ++j) {
    const double x = sensor.at(j);
    out.field[j] *= norm * std::polar(1.0, kPi * m.d * x * x / scale);
  }
  return out;
}

StatusOr<Propagated2D> PropagateCollins(const Field2D& input, const RayMatrix& m, double lambda,
                                        const Grid2D& sensor, const PropagationOptions& options) {
  FRINGE_RETURN_IF_ERROR(internal::ValidateRequest(input.grid.x, 1.0, lambda, sensor.x));
  FRINGE_RETURN_IF_ERROR(internal::ValidateRequest(input.grid.y, 1.0, lambda, sensor.y));
  Propagated2D out;
  std::mutex merge;  // out's sampling and warnings, and the first error
  Status failed = OkStatus();
  // Lines [b, e) of `from` along one axis to `to`: line k of `from` is
  // from.at(i, k) (rows) or from.at(k, i) (columns).
  auto lines = [&](const Field2D& from, bool rows, const Grid1D& to, Field2D* into) {
    const Grid1D along = rows ? from.grid.x : from.grid.y;
    const int count = rows ? from.grid.y.n : from.grid.x.n;
    ParallelFor(count, options.threads, [&](int b, int e) {
      PropagationOptions one = options;
      one.threads = 1;
      Field1D line(along);
      for (int k = b; k < e; ++k) {
        bool zero = true;
        for (int i = 0; i < along.n; ++i) {
          line[i] = rows ? from.at(i, k) : from.at(k, i);
          zero = zero && line[i] == Complex(0);
        }
        if (zero) continue;
        StatusOr<Propagated1D> r = PropagateCollins(line, m, lambda, to, one);
        const std::lock_guard<std::mutex> lock(merge);
        if (!r.ok()) {
          if (failed.ok()) failed = r.status();
          return;
        }
        for (int j = 0; j < to.n; ++j) (rows ? into->at(j, k) : into->at(k, j)) = r->field[j];
        if (out.sampling.form.empty()) out.sampling = r->sampling;
        out.sampling.max_direction_sine =
            std::max(out.sampling.max_direction_sine, r->sampling.max_direction_sine);
        MergeWarnings(std::move(r->warnings), &out.warnings);
      }
    });
  };
  Field2D mid(Grid2D{sensor.x, input.grid.y});
  lines(input, true, sensor.x, &mid);
  FRINGE_RETURN_IF_ERROR(failed);
  out.field = Field2D(sensor);
  lines(mid, false, sensor.y, &out.field);
  FRINGE_RETURN_IF_ERROR(failed);
  out.sampling.form += ", rows then columns";
  out.sampling.window_x = input.grid.x.n;
  out.sampling.window_y = input.grid.y.n;
  return out;
}

}  // namespace fringe
