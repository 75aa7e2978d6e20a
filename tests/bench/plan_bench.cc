// The plan against the render (issue 18): for every example scene and every
// accuracy-bench scene (by AUTO, and by FRESNEL, ANGULAR_SPECTRUM and WDF
// asked for by name at the default sampling), the dry run's plan
// (PlanScene), then the render from it timed (RenderPlanned, as the
// server's Render: the faster of two, FFT plans warm as in a running
// server). Prints per scene the predicted and measured
// seconds and their ratio, the planned and rendered method, and the
// render's estimate against the plan's error budget; then the spread:
// how many predictions are within 3x of the measured time, and how many
// renders took every choice their plan made and made none of their own.
// Usage: fringe-bench-plan [--examples DIR] [--quick] [--only NAME-PART] [--passes]
// (--passes: each plan's passes and the render's reason and basis too, to
// see where a prediction goes wrong.)
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "fringe/base/scratch_pool.h"
#include "bench_scenes.h"
#include "convert.h"
#include "fringe/planning/plan.h"
#include "json.h"

namespace {

using namespace fringe;

struct Row {
  std::string name;
  SceneDesc scene;
};

std::vector<Row> Examples(const std::string& dir) {
  std::vector<Row> out;
  if (dir.empty()) return out;
  std::vector<std::filesystem::path> paths;
  for (const auto& e : std::filesystem::directory_iterator(dir))
    if (e.path().extension() == ".json") paths.push_back(e.path());
  std::sort(paths.begin(), paths.end());
  for (const auto& path : paths) {
    std::ifstream in(path);
    std::stringstream text;
    text << in.rdbuf();
    v1::Scene proto;
    if (!v1::ParseJson(text.str(), &proto).empty()) continue;
    StatusOr<SceneDesc> s = server::SceneFromProto(proto);
    if (s.ok()) out.push_back({path.stem().string(), *s});
  }
  return out;
}

double Seconds(const std::chrono::steady_clock::time_point& since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

}  // namespace

int main(int argc, char** argv) {
  fringe::ConfigureRenderMemory();  // the server's (bench_util.h: UseServerMemory)
  std::string examples, only;
  bool quick = false, passes = false;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--examples") && i + 1 < argc) {
      examples = argv[++i];
    } else if (!std::strcmp(argv[i], "--quick")) {
      quick = true;
    } else if (!std::strcmp(argv[i], "--only") && i + 1 < argc) {
      only = argv[++i];
    } else if (!std::strcmp(argv[i], "--passes")) {
      passes = true;
    } else {
      std::fprintf(stderr,
                   "usage: fringe-bench-plan [--examples DIR] [--quick] [--only NAME-PART] "
                   "[--passes]\n");
      return 2;
    }
  }
  std::vector<Row> rows = Examples(examples);
  for (const bench::Case& c : bench::Cases(quick)) {
    for (Method m : {Method::kAuto, Method::kFresnel, Method::kAngularSpectrum, Method::kWdf}) {
      if (quick && m != Method::kAuto) continue;
      SceneDesc s = c.desc;
      s.method = m;
      rows.push_back({c.scene + " by " + MethodName(m), s});
    }
  }
  int planned = 0, within = 0, bracketed = 0, same_method = 0, in_budget = 0, predicted_ok = 0,
      refused_after_plan = 0, replayed = 0;
  double lo = HUGE_VAL, hi = 0;
  std::vector<double> ratios;
  std::printf("%-44s %-17s %-17s %9s %9s %6s %8s %8s %8s\n", "scene", "planned", "rendered",
              "predicted", "measured", "ratio", "plan_ms", "budget", "estimate");
  for (const Row& r : rows) {
    if (!only.empty() && r.name.find(only) == std::string::npos) continue;
    // (The plan made twice, its time the second's: FFT plans warm, as in a
    // running server, like the render's below.)
    StatusOr<RenderPlan> plan = PlanScene(r.scene);
    if (plan.ok()) {
      StatusOr<RenderPlan> again = PlanScene(r.scene);
      if (again.ok()) plan = std::move(again);
    }
    if (!plan.ok()) {
      std::printf("%-44s refused: %s\n", r.name.c_str(), plan.status().ToString().c_str());
      continue;
    }
    double measured = HUGE_VAL;
    StatusOr<RenderedImage> img = InternalError("not rendered");
    for (int k = 0; k < 2; ++k) {
      const auto start = std::chrono::steady_clock::now();
      img = RenderPlanned(r.scene, *plan);
      measured = std::min(measured, Seconds(start));
    }
    if (!img.ok()) {
      // A plan the render does not keep: counted against the plan.
      ++planned;
      ++refused_after_plan;
      std::printf("%-44s planned, but the render failed: %s\n", r.name.c_str(),
                  img.status().ToString().c_str());
      continue;
    }
    ++planned;
    const double ratio = plan->predicted_seconds / measured;
    ratios.push_back(ratio);
    lo = std::min(lo, ratio);
    hi = std::max(hi, ratio);
    within += ratio >= 1.0 / 3 && ratio <= 3;
    bracketed +=
        measured >= plan->predicted_seconds / 3 && measured <= 3 * plan->predicted_max_seconds;
    const RenderDiagnostics& d = img->diagnostics;
    same_method += d.method == plan->diagnostics.method;
    replayed += d.plan_decisions_taken == static_cast<int>(plan->decisions.size()) &&
                d.decisions_made_at_render == 0;
    in_budget += d.estimated_error <= plan->error_budget_total * (1 + 1e-9) || !d.warnings.empty();
    // The predicted parts alone (no bound the checks fill up to the tolerance).
    predicted_ok += d.estimated_error <= 2 * plan->predicted_error || !d.warnings.empty();
    std::printf("%-44s %-17s %-17s %9.4f %9.4f %6.2f %8.2f %8.2g %8.2g\n", r.name.c_str(),
                MethodName(plan->diagnostics.method), MethodName(d.method), plan->predicted_seconds,
                measured, ratio, 1e3 * plan->planning_seconds, plan->error_budget_total,
                d.estimated_error);
    if (passes) {
      for (const PlannedPass& p : plan->passes) {
        std::printf("    pass: %s, %s, samplingFactor %g, %d x %d samples, %d wavelengths, %d "
                    "components: %.4f s\n",
                    p.what.c_str(), MethodName(p.method), p.sampling_factor, p.samples_x,
                    p.samples_y, p.wavelengths, p.components, p.seconds);
      }
      std::printf("    at most %.4f s; %zu choice(s) planned, %d taken, %d made at render\n",
                  plan->predicted_max_seconds, plan->decisions.size(), d.plan_decisions_taken,
                  d.decisions_made_at_render);
      std::printf("    plan's reason: %s\n    render's reason: %s\n    render's basis: %s\n",
                  plan->diagnostics.reason.c_str(), d.reason.c_str(), d.error_basis.c_str());
    }
  }
  std::sort(ratios.begin(), ratios.end());
  const double median = ratios.empty() ? 0 : ratios[ratios.size() / 2];
  std::printf(
      "plan: %d scenes; predicted time within 3x of measured: %d of %d (ratio %.2f..%.2f, median "
      "%.2f); within [predicted / 3, 3 x the most predicted]: %d of %d; rendered by the planned "
      "method: %d of %d; planned but refused at render: %d; estimate within the plan's budget or "
      "warned: %d of %d, within twice its predicted parts or warned: %d of %d; every choice "
      "taken from the plan, none made at render: %d of %d\n",
      planned, within, planned, lo, hi, median, bracketed, planned, same_method, planned,
      refused_after_plan, in_budget, planned, predicted_ok, planned, replayed, planned);
  return planned > 0 ? 0 : 1;
}
