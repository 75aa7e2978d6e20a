#include "fringe/auto_sampling.h"

#include <algorithm>
#include <cmath>

#include "fringe/format.h"

namespace fringe {
namespace {

// Accepts `change` between two renders: the finer is within change / 3.
bool Converged(double change, double tolerance) { return change / 3 <= tolerance; }

void TakeEstimate(double change, RenderedImage* img) {
  img->diagnostics.estimated_error = std::max(img->diagnostics.estimated_error, change / 3);
  img->diagnostics.error_basis +=
      (img->diagnostics.error_basis.empty() ? "" : "; ") +
      std::string("sampling: a third of the change from half the sampling");
}

}  // namespace

StatusOr<RenderedImage> ConvergeSampling(const SceneDesc& s, RenderedImage img, int refinements,
                                         const std::string& why, const RenderAt& render) {
  const std::string reason = img.diagnostics.reason;
  double change = HUGE_VAL;
  SceneDesc coarse = s;
  coarse.sampling_factor = s.sampling_factor / 2;
  if (coarse.sampling_factor >= kMinSamplingFactor) {
    StatusOr<RenderedImage> check = render(coarse);
    if (!check.ok() && check.status().code() == StatusCode::kCancelled) return check.status();
    if (check.ok()) {
      change = RelativeL2(check->pixels, img.pixels);
      if (Converged(change, s.tolerance)) {
        img.diagnostics.reason =
            reason + "; " + why + ": samplingFactor " + FormatNumber(s.sampling_factor) +
            ", checked against half that (it changed the result by " + FormatNumber(change) + ")";
        TakeEstimate(change, &img);
        return img;
      }
    }
  }
  SceneDesc finer = s;
  for (int k = 0; k < refinements && finer.sampling_factor * 2 <= kMaxSamplingFactor; ++k) {
    finer.sampling_factor *= 2;
    StatusOr<RenderedImage> next = render(finer);
    if (!next.ok() && next.status().code() == StatusCode::kCancelled) return next.status();
    if (!next.ok()) {  // keep the coarser result; the warning below says so
      finer.sampling_factor /= 2;
      break;
    }
    change = RelativeL2(img.pixels, next->pixels);
    img = *std::move(next);
    img.diagnostics.reason = reason + "; " + why + ": refined to samplingFactor " +
                             FormatNumber(finer.sampling_factor) + " (the last doubling changed " +
                             "the result by " + FormatNumber(change) + ")";
    if (Converged(change, s.tolerance)) {
      TakeEstimate(change, &img);
      return img;
    }
  }
  img.diagnostics.warnings.push_back(
      {WarningCode::kUndersampled,
       "the result had not converged: at samplingFactor " + FormatNumber(finer.sampling_factor) +
           " the last check changed it by " + FormatNumber(change) +
           " > 3 x tolerance; raise samplingFactor or max-grating-samples"});
  return img;
}

}  // namespace fringe
