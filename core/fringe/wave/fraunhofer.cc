#include "fringe/wave/fraunhofer.h"

#include <cmath>
#include <numbers>

#include "fringe/base/format.h"
#include "fringe/wave/propagation_internal.h"

namespace fringe {
namespace {

constexpr double kPi = std::numbers::pi;

// The quadratic input phase Fraunhofer drops: pi a^2 / (lambda z), a = max |xi|.
void CheckFarField(const internal::Span& s, double z, double lambda, std::vector<Warning>* warnings,
                   double* worst) {
  if (s.empty()) return;
  const double a = std::max(std::abs(s.lo), std::abs(s.hi));
  const double phase = kPi * a * a / (lambda * z);
  if (phase > *worst) *worst = phase;
  if (phase > 0.1 * kPi && phase == *worst) {
    warnings->push_back(
        {WarningCode::kOutsideFarField,
         "Fraunhofer drops a phase of up to " + FormatNumber(phase) +
             " rad across the input (over 0.1 pi: not the far field); set method to FRESNEL, "
             "ANGULAR_SPECTRUM or AUTO, or increase distance"});
  }
}

}  // namespace

StatusOr<Propagated1D> PropagateFraunhofer(const Field1D& input, double z, double lambda,
                                           const Grid1D& sensor, const PropagationOptions&) {
  FRINGE_RETURN_IF_ERROR(internal::ValidateRequest(input.grid, z, lambda, sensor));
  Propagated1D out;
  out.sampling.form = "scaled DFT (chirp-z)";
  out.sampling.window_x = input.grid.n;
  const internal::Span support = internal::SupportOf(input);
  internal::Diagnose(support, input.grid.pitch, internal::SpanOf(sensor), z, lambda, "x",
                     &out.sampling, &out.warnings);
  double worst = 0;
  CheckFarField(support, z, lambda, &out.warnings, &worst);
  out.field = internal::DirectSumToSensor(input, sensor, lambda * z);
  internal::ApplyFresnelOutputPhase(z, lambda, &out.field);
  return out;
}

StatusOr<Propagated2D> PropagateFraunhofer(const Field2D& input, double z, double lambda,
                                           const Grid2D& sensor,
                                           const PropagationOptions& options) {
  FRINGE_RETURN_IF_ERROR(internal::ValidateRequest(input.grid.x, z, lambda, sensor.x));
  FRINGE_RETURN_IF_ERROR(internal::ValidateRequest(input.grid.y, z, lambda, sensor.y));
  Propagated2D out;
  out.sampling.form = "scaled DFT (chirp-z)";
  out.sampling.window_x = input.grid.x.n;
  out.sampling.window_y = input.grid.y.n;
  const internal::Span sx = internal::SupportAlongX(input), sy = internal::SupportAlongY(input);
  internal::Diagnose(sx, input.grid.x.pitch, internal::SpanOf(sensor.x), z, lambda, "x",
                     &out.sampling, &out.warnings);
  internal::Diagnose(sy, input.grid.y.pitch, internal::SpanOf(sensor.y), z, lambda, "y",
                     &out.sampling, &out.warnings);
  double worst = 0;
  internal::Span radial = sx;
  if (!sy.empty()) {
    // The dropped phase is pi (xi^2 + eta^2) / (lambda z): use the corner.
    const double ax = std::max(std::abs(sx.lo), std::abs(sx.hi)),
                 ay = std::max(std::abs(sy.lo), std::abs(sy.hi));
    radial = {-std::hypot(ax, ay), std::hypot(ax, ay)};
  }
  CheckFarField(radial, z, lambda, &out.warnings, &worst);
  out.field = internal::DirectSumToSensor(input, sensor, lambda * z, options.threads);
  internal::ApplyFresnelOutputPhase(z, lambda, &out.field);
  return out;
}

}  // namespace fringe
