// A render's plan, made before any work: what a dashboard shows before the
// user presses render, what a script checks before a sweep, and what the
// response reports beside what the render measured.
//
// It is the render's own choice code run dry (RenderOptions::plan): every
// executor chooses its dimension, method, grid and source sampling exactly
// as it would, records the pass with its predicted cost, and stops before
// the work. What only the rendered data can decide (the convergence
// ladder's check, FRESNEL's landing check over the sensor, the held-out
// wavelengths, an estimate measured on the result) is listed in `checks`:
// those may add passes or change the method, and the response says so.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "fringe/base/status.h"
#include "fringe/planning/decision_tape.h"
#include "fringe/render/render.h"

namespace fringe {

// One part of the error the plan expects, relative L2 of the intensity.
struct ErrorPart {
  std::string part;  // "method", "sampling", "light band", "wavelength interpolation", "source"
  double estimate = 0;
  std::string basis;      // what the figure rests on
  bool measured = false;  // a bound the render measures (the ladder's check), not a prediction
};

struct RenderPlan {
  // What the render reports before its checks: method and reason,
  // dimension and reason, the grating grid, wavelengths rendered, the
  // source's coherent parts, Fresnel number and angle, estimate, warnings
  // it can foresee.
  RenderDiagnostics diagnostics;
  int width = 0, height = 0, channels = 0;
  std::vector<PlannedPass> passes;  // in order, the ladder's checks included
  std::vector<ErrorPart> error_budget;
  // The budget's sum: its predicted parts, plus the bounds of the parts
  // the render's checks measure (where any check runs, "checked at render"
  // takes what the tolerance leaves, so the total is then the tolerance).
  double error_budget_total = 0;
  double predicted_error = 0;    // the predicted parts alone
  int threads = 1;               // the render's, as resolved
  double predicted_seconds = 0;  // wall time with those threads, every pass
  // Every refinement the checks may add taken (the ladder's doublings, an
  // exact re-render): the most the render should take.
  double predicted_max_seconds = 0;
  double memory_bytes = 0;          // the largest pass's working memory and the output's planes
  std::vector<std::string> checks;  // what the render measures that may change the plan
  double planning_seconds = 0;      // what making this plan took
  // AUTO's method choices the dry run made, for RenderPlanned to take.
  std::vector<TapedDecision> decisions;
};

// One overall progress over a render's passes: each pass (the ladder's
// renders, each reporting 0..1 from its "plan" stage on) weighed by its
// planned seconds, the stage named "(pass k of n)"; never going back.
// Where the checks may add passes, the planned ones fill 0.9 of the bar
// and each further one half of what is left: it reaches 1 only when the
// last planned pass ends and none may follow. Feed it
// RenderOptions::progress's calls.
class PassProgress {
 public:
  using Sink = std::function<void(const std::string& stage, double fraction)>;
  // `plan` may be null (one pass, unweighted).
  PassProgress(const RenderPlan* plan, Sink out);
  void operator()(const std::string& stage, double fraction);

 private:
  struct State {
    std::vector<double> weights;
    int pass = 0;
    bool started = false;
    double done = 0, last = 0;
    double scale = 1;  // of the bar the planned passes fill
    double base = 0;   // the bar where the current pass began
  };
  std::shared_ptr<State> state_;
  Sink out_;
};

// The error budget of a ray request (PlanSceneRays): the render the rays
// are checked against, its own estimate ("method and sampling"), and the
// rays binned on the sensor against it ("rays", measured), where measured.
struct RayPlan;
std::vector<ErrorPart> RayErrorBudget(const RayPlan& rays);

// Errors: those the render would return before any work (INVALID_ARGUMENT
// naming the field, RESOURCE_EXHAUSTED naming the limit, UNIMPLEMENTED).
StatusOr<RenderPlan> PlanScene(const SceneDesc& scene, const RenderOptions& options = {});

// Renders `scene` by `plan` (PlanScene's for it): AUTO's line choices are
// taken from the plan's decisions where they still hold (decision_tape.h),
// not made again, and the diagnostics
// count those taken and any made at render (plan_decisions_taken,
// decisions_made_at_render). `options.decisions` is its own.
StatusOr<RenderedImage> RenderPlanned(const SceneDesc& scene, const RenderPlan& plan,
                                      const RenderOptions& options = {});

}  // namespace fringe
