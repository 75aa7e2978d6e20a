#include "fringe/planning/auto_sampling.h"

#include <algorithm>
#include <cmath>

#include "fringe/base/format.h"
#include "fringe/base/relative_l2.h"

namespace fringe {
namespace {

// Roache's grid convergence index with the observed order: the finer of two
// renders whose change is c, where the change one doubling earlier was
// c_prev, is within Fs c / (r - 1) of converged, r = c_prev / c = 2^p. The
// observed ratio is held to [2, 8] (first to third order: a coarse level cut
// by its band makes r meaningless beyond that) and Fs = 1.25, the index's
// safety factor for three grids. On the bench's disk on axis at N = 10 the
// ratios were 8.6 (observed) and 5.8 (true): the estimate 5.4e-3 for a true
// error of 4.9e-3.
struct Estimate {
  double error;
  std::string basis;
};

Estimate FromTwo(double change) {
  return {change / 3, "sampling: a third of the change from half the sampling"};
}

Estimate FromThree(double change, double previous_change) {
  const double r = change > 0 ? std::clamp(previous_change / change, 2.0, 8.0) : 8.0;
  return {1.25 * change / (r - 1),
          "sampling: the grid convergence index of the last two changes (" +
              FormatNumber(previous_change) + ", " + FormatNumber(change) + ": observed order " +
              FormatNumber(std::log2(r)) + ")"};
}

// A grid 3/4 as fine, commensurate with neither of the others: its change
// itself. (Where the convergence is regular, the change from half the
// sampling says as much, and the larger is kept; where a grating's edges
// fall alike on the grids of samplingFactor 1 and 1/2, this change is what
// shows it: 0.043 for a true 0.031. Over (4/3)^2 - 1, or with Roache's 3,
// it had made a Talbot line 3x and an aliasing one 7x of their errors;
// Roache's 3 on the change from half had made aliasing ones 2.4-5.6x.)
Estimate FromOffset(double change) {
  return {change, "sampling: the change from 3/4 of the sampling"};
}

void Take(const Estimate& e, RenderedImage* img) {
  img->diagnostics.estimated_error = std::max(img->diagnostics.estimated_error, e.error);
  img->diagnostics.error_basis += (img->diagnostics.error_basis.empty() ? "" : "; ") + e.basis;
}

}  // namespace

StatusOr<RenderedImage> ConvergeSampling(const SceneDesc& s, RenderedImage img, int refinements,
                                         const std::string& why, const RenderAt& render,
                                         LadderChecks checks) {
  const std::string reason = img.diagnostics.reason;
  // (Where the sensor's point samples alias, convergence is irregular
  // too: a crossed grating at N = 12.9 on 11 x 11 pixels had been 0.013 off
  // under a third of its check's change, 0.0057.)
  const bool offset = checks.offset || img.diagnostics.sensor_aliases;
  double change = HUGE_VAL;
  double offset_change = 0;  // the last check against 3/4 of a sampling
  SceneDesc coarse = s;
  coarse.sampling_factor = s.sampling_factor / 2;
  // With checks.offset, whether `at`'s result `r` also holds against 3/4
  // of its sampling (the estimate e and the account `how` take it in).
  auto offset_holds = [&](const SceneDesc& at, const RenderedImage& r, Estimate* e,
                          std::string* how) -> StatusOr<bool> {
    SceneDesc off = at;
    off.sampling_factor = at.sampling_factor * 0.75;
    if (!offset || off.sampling_factor < kMinSamplingFactor) return true;
    StatusOr<RenderedImage> c = render(off, RenderRole::kComparison);
    if (!c.ok() && c.status().code() == StatusCode::kCancelled) return c.status();
    if (!c.ok() || c->pixels.empty()) return true;
    offset_change = RelativeL2(c->pixels, r.pixels);
    *how += " and against 3/4 of it (" + FormatNumber(offset_change) + ")";
    const Estimate o = FromOffset(offset_change);
    e->error = std::max(e->error, o.error);
    e->basis += ", the larger of it and " + o.basis;
    return e->error <= s.tolerance;
  };
  // A dry run (no pixels): the check it would render, and what may follow.
  if (img.pixels.empty() && img.width * img.height > 0) {
    if (coarse.sampling_factor >= kMinSamplingFactor) {
      StatusOr<RenderedImage> check = render(coarse, RenderRole::kComparison);
      if (!check.ok() && check.status().code() == StatusCode::kCancelled) return check.status();
    }
    Estimate none{0, ""};
    std::string ignored;
    FRINGE_RETURN_IF_ERROR(offset_holds(s, img, &none, &ignored).status());
    img.diagnostics.reason = reason + "; " + why + ": samplingFactor " +
                             FormatNumber(s.sampling_factor) +
                             ", to be checked against half that (refined by doubling, up to " +
                             std::to_string(refinements) + " times, while the check fails)";
    img.diagnostics.ladder_refinements = refinements;
    return img;
  }
  if (coarse.sampling_factor >= kMinSamplingFactor) {
    StatusOr<RenderedImage> check = render(coarse, RenderRole::kComparison);
    if (!check.ok() && check.status().code() == StatusCode::kCancelled) return check.status();
    if (check.ok()) {
      change = RelativeL2(check->pixels, img.pixels);
      Estimate e = FromTwo(change);
      std::string how =
          "checked against half that (it changed the result by " + FormatNumber(change) + ")";
      // Not within the tolerance by the assumed order: a quarter of the
      // sampling (1/16 of the render in 2D) tells the observed order, which
      // can accept it before a doubling (4x the cost in 2D) does, where even
      // the fastest order it credits could.
      SceneDesc quarter = s;
      quarter.sampling_factor = s.sampling_factor / 4;
      if (e.error > s.tolerance && FromThree(change, HUGE_VAL).error <= s.tolerance &&
          quarter.sampling_factor >= kMinSamplingFactor) {
        StatusOr<RenderedImage> q = render(quarter, RenderRole::kComparison);
        if (!q.ok() && q.status().code() == StatusCode::kCancelled) return q.status();
        if (q.ok()) {
          const double previous = RelativeL2(q->pixels, check->pixels);
          e = FromThree(change, previous);
          how += " and half that against a quarter (" + FormatNumber(previous) + ")";
        }
      }
      bool holds = e.error <= s.tolerance;
      if (holds) {
        FRINGE_ASSIGN_OR_RETURN(holds, offset_holds(s, img, &e, &how));
      }
      if (holds) {
        img.diagnostics.reason = reason + "; " + why + ": samplingFactor " +
                                 FormatNumber(s.sampling_factor) + ", " + how;
        Take(e, &img);
        return img;
      }
    }
  }
  SceneDesc finer = s;
  for (int k = 0; k < refinements && finer.sampling_factor * 2 <= kMaxSamplingFactor; ++k) {
    finer.sampling_factor *= 2;
    StatusOr<RenderedImage> next = render(finer, RenderRole::kCandidate);
    if (!next.ok() && next.status().code() == StatusCode::kCancelled) return next.status();
    if (!next.ok()) {  // keep the coarser result; the warning below says so
      finer.sampling_factor /= 2;
      break;
    }
    const double previous = change;
    change = RelativeL2(img.pixels, next->pixels);
    img = *std::move(next);
    img.diagnostics.reason = reason + "; " + why + ": refined to samplingFactor " +
                             FormatNumber(finer.sampling_factor) + " (the last doubling changed " +
                             "the result by " + FormatNumber(change) + ")";
    Estimate e = std::isfinite(previous) ? FromThree(change, previous) : FromTwo(change);
    bool holds = e.error <= s.tolerance;
    std::string how;
    if (holds) {
      FRINGE_ASSIGN_OR_RETURN(holds, offset_holds(finer, img, &e, &how));
    }
    if (holds) {
      img.diagnostics.reason += how;
      Take(e, &img);
      return img;
    }
  }
  // The estimate is at least what the last check saw (it had kept the
  // solver's 1e-3 beside a change of 0.011), and the reason says why the
  // ladder ran.
  // (The change itself, not a third: a third assumes the convergence that
  // failed; a tilted grating had been 0.017 off under 0.0057.)
  if (std::isfinite(change)) {
    // (With the last check against 3/4 of the sampling where that is larger.)
    Take({std::max(change, offset_change), "sampling: the last change, not converged"}, &img);
  }
  if (img.diagnostics.reason.find(why) == std::string::npos) {
    img.diagnostics.reason +=
        "; " + why + ": stopped at samplingFactor " + FormatNumber(finer.sampling_factor);
  }
  img.diagnostics.warnings.push_back(
      {WarningCode::kUndersampled,
       "the result had not converged: at samplingFactor " + FormatNumber(finer.sampling_factor) +
           (std::isfinite(change)
                ? " the last check changed it by " + FormatNumber(std::max(change, offset_change)) +
                      ", over the tolerance by its convergence estimate"
                : std::string(" no check could be rendered")) +
           "; raise samplingFactor, tolerance or the server's --max-window-samples and "
           "--max-grating-samples"});
  return img;
}

}  // namespace fringe
