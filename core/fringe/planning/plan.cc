#include "fringe/planning/plan.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <thread>

#include "fringe/base/format.h"
#include "fringe/base/parallel.h"
#include "fringe/phase_space/scene_wdf.h"

namespace fringe {
namespace {

// Measured on the development machine (2 cores): the renders' parallel
// parts (FFTW's threads, the line renders' wavelengths) give about this
// power of the thread count; and a render's fixed cost (validation, the
// grating's description, the output's composition) per output sample.
constexpr double kThreadPower = 0.6;
constexpr double kFixedSeconds = 1e-4, kComposeWork = 3e-9;

bool IsExact(Method m) { return m == Method::kAngularSpectrum || m == Method::kRayleighSommerfeld; }

bool LadderPlanned(const RenderDiagnostics& d) { return d.ladder_refinements > 0; }

// The tolerance shared among the parts: each predicted figure (or, for a
// part a check bounds, its bound), then what the render's checks may accept
// of the rest (measured at render): the convergence ladder's sampling
// check, FRESNEL's landing error over the sensor.
void Budget(RenderPlan* plan, const SceneDesc& s) {
  const RenderDiagnostics& d = plan->diagnostics;
  const double own = std::max(0.0, d.estimated_error - d.source_error - d.band_error);
  std::vector<ErrorPart>& parts = plan->error_budget;
  if (!IsExact(d.method)) parts.push_back({"method", own, d.error_basis, false});
  if (d.band_error > 0) {
    parts.push_back(
        {"light band", d.band_error, "the light beyond the WDF's narrowed band of directions"});
  }
  if (d.source_error > 0) {
    parts.push_back(
        {"source", d.source_error, "the extended source's rule (its coherence 2 J1(v) / v)"});
  }
  if (d.wavelengths_rendered < d.wavelengths) {
    parts.push_back({"wavelength interpolation", 0.5 * s.tolerance,
                     "at most: the held-out wavelengths are accepted within tolerance / 2, else "
                     "every wavelength is rendered",
                     true});
  }
  const bool factored = std::any_of(plan->passes.begin(), plan->passes.end(),
                                    [](const PlannedPass& p) { return p.factored; });
  if (factored) {
    // (SeparableRenderOptions' factoring tolerance, render.cc's LowRankOptions.)
    parts.push_back({"low-rank truncation", 2 * std::min(1e-3, s.tolerance / 10),
                     "at most: the factoring keeps the field within min(1e-3, tolerance / 10), "
                     "twice that in intensity (measured at render)",
                     true});
  }
  if (IsExact(d.method)) parts.push_back({"sampling", own, d.error_basis, false});
  double others = 0;
  for (const ErrorPart& p : parts) others += p.estimate;
  std::vector<std::string> checked;
  if (LadderPlanned(d))
    checked.push_back("the convergence ladder's check against half the sampling");
  if (d.method == Method::kFresnel && s.elements.empty()) {
    checked.push_back(s.method == Method::kAuto
                          ? "FRESNEL's landing error over the sensor (over it: an exact re-render)"
                          : "FRESNEL's landing error over the sensor (over it: a warning)");
  }
  if (d.method == Method::kWdf && d.landing_checked) {
    checked.push_back("the WDF's paraxial rays' landing error over the sensor");
  }
  if (!checked.empty() && others < s.tolerance) {
    std::string basis = "what the tolerance leaves beside the parts above, measured at render by ";
    for (std::size_t i = 0; i < checked.size(); ++i) basis += (i ? " and " : "") + checked[i];
    parts.push_back({"checked at render", s.tolerance - others, basis, true});
  }
  for (const ErrorPart& p : parts) {
    plan->error_budget_total += p.estimate;
    if (!p.measured) plan->predicted_error += p.estimate;
  }
}

void Checks(RenderPlan* plan, const SceneDesc& s) {
  const RenderDiagnostics& d = plan->diagnostics;
  if (LadderPlanned(d)) {
    plan->checks.push_back(
        "the convergence ladder: the render is compared with one at half its sampling (a pass "
        "above); where the change is over the tolerance it is refined by doubling, each "
        "doubling " +
        std::string(d.dimension == Dimension::k2D ? "4x" : "2x") + " the first pass's cost");
  }
  if (s.method == Method::kAuto && d.method == Method::kFresnel && s.elements.empty()) {
    plan->checks.push_back(
        "FRESNEL's landing-error check over the sensor, on the result: where it is over the "
        "tolerance AUTO renders again by an exact solver (ANGULAR_SPECTRUM, or the direct sum "
        "on few pixels)");
  }
  if (d.method == Method::kWdf && d.landing_checked) {
    plan->checks.push_back(
        "the WDF's paraxial rays' landing error over the sensor, on the result: it joins the "
        "estimate, and where its slices land over the tolerance the exact shear renders it "
        "instead");
  }
  if (d.wavelengths_rendered < d.wavelengths) {
    plan->checks.push_back(
        "the held-out wavelengths: interpolated planes are kept where they are within "
        "tolerance / 2 of rendered ones, else the other wavelengths are rendered too");
  }
  const bool low_rank_checked =
      s.method == Method::kAuto && d.method == Method::kWdf &&
      (d.dimension == Dimension::kLowRank || d.dimension == Dimension::kSeparable) &&
      !(s.sensor.pixels_y == 1);
  if (d.rank_forecast && !low_rank_checked) {
    plan->checks.push_back(
        "AUTO's weighing of the low-rank WDF against FRESNEL: made again at render on what the "
        "factoring finds and the cache holds, where it may take the other");
  }
  if (low_rank_checked) {
    plan->checks.push_back(
        "the low-rank WDF after factoring: its rank prices its sums against FRESNEL's "
        "transforms, and its truncation joins the estimate; over the tolerance, AUTO renders by "
        "FRESNEL instead");
  }
}

}  // namespace

StatusOr<RenderPlan> PlanScene(const SceneDesc& scene, const RenderOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  RenderOptions dry = options;
  std::vector<PlannedPass> passes;
  dry.plan = &passes;
  dry.progress = nullptr;
  DecisionTape tape;  // recording
  dry.decisions = &tape;
  FRINGE_ASSIGN_OR_RETURN(RenderedImage img, RenderScene(scene, dry));
  RenderPlan plan;
  plan.decisions = tape.decisions();
  plan.diagnostics = std::move(img.diagnostics);
  plan.width = img.width;
  plan.height = img.height;
  plan.channels = img.channels;
  plan.passes = std::move(passes);
  plan.threads = ThreadsFor(options.threads);
  const RenderDiagnostics& d = plan.diagnostics;
  // (sensor.integrate averages sub-samples along y only on a 2D sensor.)
  const int kx = scene.sensor.integrate ? 4 : 1, ky = scene.sensor.pixels_y > 1 ? kx : 1;
  const double samples =
      static_cast<double>(scene.sensor.pixels_x) * scene.sensor.pixels_y * kx * ky;
  double work = 0, bytes = 0;
  for (const PlannedPass& p : plan.passes) {
    work += p.seconds;
    bytes = std::max(bytes, p.bytes);
  }
  const double compose = kComposeWork * samples * std::max(1, d.wavelengths) * plan.passes.size();
  const double speedup = std::pow(static_cast<double>(plan.threads), kThreadPower);
  plan.predicted_seconds = kFixedSeconds + (work + compose) / speedup;
  // What the checks may add: the ladder's doublings (its check, the last
  // pass, is a pinned render at half the sampling over the whole spectrum:
  // one at the plan's sampling costs `step` times it, each doubling `step`
  // times more), FRESNEL's exact re-render (priced at twice its pass; none
  // behind elements), the other wavelengths.
  const double first = plan.passes.empty() ? 0.0 : plan.passes.front().seconds;
  double more = 0;
  if (LadderPlanned(d) && !plan.passes.empty()) {
    const double step = d.dimension == Dimension::k2D || d.dimension == Dimension::kLowRank ? 4 : 2;
    // (Each doubling's render pays what the plan's render does, FRESNEL's
    // own check included, which its comparison pass skips: a one-pixel
    // FRESNEL ladder refined 3 times had taken 0.032 s where 0.022 s was
    // the most predicted.)
    const double at_plan = std::max(step * plan.passes.back().seconds, first);
    for (int doubling = 1; doubling <= d.ladder_refinements; ++doubling)
      more += at_plan * std::pow(step, doubling);
  }
  if (scene.method == Method::kAuto && d.method == Method::kFresnel && scene.elements.empty()) {
    more += 2 * first;
  }
  if (d.wavelengths_rendered < d.wavelengths) {
    more += work * (d.wavelengths - d.wavelengths_rendered) / std::max(1, d.wavelengths_rendered);
  }
  plan.predicted_max_seconds = plan.predicted_seconds + more / speedup;
  // The output's spectral planes (doubles) and the image (floats).
  plan.memory_bytes = bytes + 8.0 * samples * std::max(1, d.wavelengths) +
                      4.0 * scene.sensor.pixels_x * scene.sensor.pixels_y * plan.channels;
  Budget(&plan, scene);
  Checks(&plan, scene);
  plan.planning_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return plan;
}

StatusOr<RenderedImage> RenderPlanned(const SceneDesc& scene, const RenderPlan& plan,
                                      const RenderOptions& options) {
  DecisionTape tape(plan.decisions);
  RenderOptions o = options;
  o.decisions = &tape;
  FRINGE_ASSIGN_OR_RETURN(RenderedImage img, RenderScene(scene, o));
  img.diagnostics.plan_decisions_taken = tape.taken();
  img.diagnostics.decisions_made_at_render = tape.made();
  return img;
}

PassProgress::PassProgress(const RenderPlan* plan, Sink out)
    : state_(std::make_shared<State>()), out_(std::move(out)) {
  if (plan != nullptr) {
    for (const PlannedPass& p : plan->passes)
      state_->weights.push_back(std::isfinite(p.seconds) && p.seconds > 0 ? p.seconds : 1e-9);
    // Passes the checks may add (a doubling, an exact re-render) are not
    // in the plan: the planned ones fill all but a tenth of the bar.
    if (plan->diagnostics.ladder_refinements > 0 || !plan->checks.empty()) state_->scale = 0.9;
  } else {
    state_->scale = 0.9;  // no plan: further passes may come
  }
  if (state_->weights.empty()) state_->weights.push_back(1);
}

void PassProgress::operator()(const std::string& stage, double fraction) {
  State& s = *state_;
  const int planned = static_cast<int>(s.weights.size());
  // Each pass opens with its "plan" stage at 0.
  if (stage == "plan" && fraction == 0) {
    if (s.started) {
      if (s.pass < planned) s.done += s.weights[static_cast<std::size_t>(s.pass)];
      ++s.pass;
      s.base = s.last;
    }
    s.started = true;
  }
  const double f = std::isfinite(fraction) ? std::clamp(fraction, 0.0, 1.0) : 0.0;
  double overall;
  if (s.pass < planned) {
    double total = 0;
    for (double w : s.weights) total += w;
    overall = s.scale * (s.done + s.weights[static_cast<std::size_t>(s.pass)] * f) / total;
  } else {
    // A pass beyond the plan: half of what is left of the bar.
    overall = s.base + 0.5 * (1 - s.base) * f;
  }
  s.last = std::clamp(std::max(s.last, overall), 0.0, 1.0);
  const int n = std::max(planned, s.pass + 1);
  if (out_) {
    out_(n > 1 ? stage + " (pass " + std::to_string(s.pass + 1) + " of " + std::to_string(n) + ")"
               : stage,
         s.last);
  }
}

std::vector<ErrorPart> RayErrorBudget(const RayPlan& rays) {
  std::vector<ErrorPart> parts;
  if (rays.binned_error < 0) return parts;  // (not measured: the plan's warning says so)
  parts.push_back({"method and sampling", rays.render_error,
                   "the render the rays are checked against (" + rays.render_basis + ")", false});
  parts.push_back({"rays", rays.binned_error,
                   std::to_string(rays.rays) +
                       " rays binned on the sensor's pixels against that render (pixel averages)",
                   true});
  return parts;
}

}  // namespace fringe
