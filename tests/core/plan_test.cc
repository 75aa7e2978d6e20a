// The dry run (plan.h): the render's own choices, without the work.
#include "fringe/planning/plan.h"

#include <gtest/gtest.h>

#include <set>
#include <string>
#include <vector>

#include "fringe/phase_space/wdf_projection.h"
#include "fringe/phase_space/wdf_store.h"
#include "fringe/render/line_render.h"
#include "fringe/scene/spectrum.h"
#include "scene_test_util.h"

namespace fringe {
namespace {

using testing::Scene;

struct Named {
  std::string name;
  SceneDesc scene;
};

// A grating in white light whose orders land far off the axis: AUTO's
// achromatic WDF (FRESNEL's landing check is predicted to flag it) is over
// its memory limit.
SceneDesc WhiteLightGratingWide() {
  SceneDesc s = Scene(AmplitudeGrating{.period = 10e-6, .width = 0.5e-3}, 0.02, {8e-3, 0, 1040, 1});
  s.spectrum = Illuminant{IlluminantName::kD65, 400e-9, 700e-9, 4};
  return s;
}

// One scene per path of RenderPlanes, and the ladder's.
std::vector<Named> Paths() {
  std::vector<Named> out;
  out.push_back({"1D slit", Scene(Slit{100e-6}, 0.05, {4e-3, 1e-3, 256, 8})});
  out.push_back(
      {"separable rectangle", Scene(RectAperture{60e-6, 40e-6}, 2e-3, {400e-6, 400e-6, 48, 48})});
  out.push_back(
      {"disk, FRESNEL in 2D", Scene(CircularAperture{50e-6}, 2e-3, {240e-6, 240e-6, 64, 64})});
  {
    SceneDesc s = Scene(CircularAperture{50e-6}, 2e-3, {240e-6, 240e-6, 96, 96});
    s.method = Method::kAngularSpectrum;
    out.push_back({"disk by ANGULAR_SPECTRUM on the ladder", s});
  }
  {
    SceneDesc s = Scene(DoubleSlit{20e-6, 100e-6}, 0.05, {1.2e-3, 0, 301, 1});
    s.source = ExtendedSource{1e-3, 0.2};
    out.push_back({"double slit, extended source", s});
  }
  {
    SceneDesc s =
        Scene(AmplitudeGrating{.period = 10e-6, .width = 100e-6}, 20e-3, {3.2e-3, 0, 400, 1});
    s.spectrum = Illuminant{IlluminantName::kD65, 400e-9, 700e-9, 12};
    out.push_back({"white light, fewer wavelengths", s});
  }
  out.push_back(
      {"unbounded grating", Scene(AmplitudeGrating{.period = 20e-6}, 1.4e-3, {100e-6, 0, 200, 1})});
  {
    SceneDesc s = Scene(Pinholes{20e-6, {{-30e-6, 0}, {30e-6, 0}}}, 5e-3, {400e-6, 400e-6, 32, 32});
    s.method = Method::kWdf;
    out.push_back({"pinholes by the low-rank WDF", s});
  }
  // AUTO's ways out where the exact solver's window is over its limit
  // (the plan had taken ANGULAR_SPECTRUM at 17.7 GB where the render took
  // FRESNEL), and its rank-aware choice where the factoring is made at
  // render (the plan had said FRESNEL).
  out.push_back({"a small disk near, AUTO out of the window limit",
                 Scene(CircularAperture{20e-6}, 0.6e-3, {3e-3, 3e-3, 128, 128})});
  out.push_back({"a small rectangle near, AUTO out of the window limit",
                 Scene(RectAperture{20e-6, 30e-6}, 0.6e-3, {3e-3, 3e-3, 128, 128})});
  {
    SceneDesc s = Scene(CircularAperture{0.3e-3}, 0.02, {2e-3, 2e-3, 32, 32});
    s.source = ExtendedSource{2e-3, 0.5};
    out.push_back({"a disk under an extended source, the low-rank WDF made at render", s});
  }
  {
    SceneDesc s = Scene(RectAperture{60e-6, 40e-6}, 2e-3, {400e-6, 400e-6, 48, 48});
    s.source = ExtendedSource{1e-3, 0.2};
    s.method = Method::kWdf;
    out.push_back({"a rectangle under an extended source by the WDF: rank 1", s});
  }
  {
    SceneDesc s = Scene(CircularAperture{0.3e-3}, 0.02, {2e-3, 0, 256, 1});
    s.source = ExtendedSource{2e-3, 0.5};
    out.push_back({"a disk under an extended source on a line sensor, the forecast at render", s});
  }
  out.push_back({"white light grating, its WDF over the limit and FRESNEL flagged",
                 WhiteLightGratingWide()});
  {
    SceneDesc s = Scene(Slit{200e-6}, 0.1, {2e-3, 0, 256, 1});
    s.elements = {LensElement{0.05}};
    s.distance = 0.05;
    out.push_back({"slit before a lens, at its focus", s});
  }
  return out;
}

TEST(Plan, ChoosesWhatTheRenderChoosesOnEveryPath) {
  for (const Named& n : Paths()) {
    SCOPED_TRACE(n.name);
    RenderOptions o;
    o.threads = 1;
    StatusOr<RenderPlan> plan = PlanScene(n.scene, o);
    ASSERT_TRUE(plan.ok()) << plan.status();
    StatusOr<RenderedImage> img = RenderPlanned(n.scene, *plan, o);
    ASSERT_TRUE(img.ok()) << img.status();
    const RenderDiagnostics &p = plan->diagnostics, &r = img->diagnostics;
    // The render took every choice the plan made, made none of its own
    // where no check could send it elsewhere, and drew what a render
    // deciding for itself draws.
    EXPECT_EQ(r.plan_decisions_taken, static_cast<int>(plan->decisions.size()));
    // (Made at render only where the plan said a check decides: the
    // held-out wavelengths rendered after all, the low-rank forecast.)
    bool may_decide = false;
    for (const std::string& c : plan->checks) {
      may_decide = may_decide || c.find("held-out") != std::string::npos ||
                   c.find("low-rank WDF after factoring") != std::string::npos ||
                   c.find("weighing of the low-rank WDF") != std::string::npos;
    }
    if (!may_decide) {
      EXPECT_EQ(r.decisions_made_at_render, 0);
    }
    StatusOr<RenderedImage> own = RenderScene(n.scene, o);
    ASSERT_TRUE(own.ok()) << own.status();
    EXPECT_EQ(own->pixels, img->pixels);
    EXPECT_EQ(own->diagnostics.reason, r.reason);
    EXPECT_EQ(p.method, r.method) << p.reason << "\nrendered: " << r.reason;
    EXPECT_EQ(p.dimension, r.dimension);
    // One regime for the scene (regime.h), planned or rendered.
    EXPECT_EQ(p.fresnel_number, r.fresnel_number);
    EXPECT_EQ(p.max_angle, r.max_angle);
    EXPECT_EQ(p.coherent_components, r.coherent_components);
    EXPECT_EQ(p.wavelengths, r.wavelengths);
    if (p.wavelengths_rendered < p.wavelengths && r.wavelengths_rendered == r.wavelengths) {
      // The held-out check failed at render: every wavelength, each subset
      // on its own grid. The plan said it might.
      bool held_out = false;
      for (const std::string& c : plan->checks)
        held_out = held_out || c.find("held-out") != std::string::npos;
      EXPECT_TRUE(held_out);
    } else {
      EXPECT_EQ(p.wavelengths_rendered, r.wavelengths_rendered) << r.wavelength_reason;
    }
    // An unbounded grating's samples per period are found at render (its
    // coefficients' convergence): 0 in the plan. Elsewhere the grid is the
    // plan's, where the held-out check failed too (the first subset's: it
    // holds the spectrum's ends).
    if (n.name != "unbounded grating") {
      EXPECT_EQ(p.grating_samples_x, r.grating_samples_x);
      EXPECT_EQ(p.grating_samples_y, r.grating_samples_y);
    } else {
      EXPECT_EQ(p.grating_samples_x, 0);
    }
    EXPECT_EQ(plan->width, img->width);
    EXPECT_EQ(plan->height, img->height);
    EXPECT_EQ(plan->channels, img->channels);
    ASSERT_FALSE(plan->passes.empty());
    EXPECT_EQ(plan->passes.front().method, p.method);
    EXPECT_GT(plan->predicted_seconds, 0);
    EXPECT_GE(plan->predicted_max_seconds, plan->predicted_seconds);
    EXPECT_GT(plan->memory_bytes, 0);
    ASSERT_FALSE(plan->error_budget.empty());
    double sum = 0;
    for (const ErrorPart& e : plan->error_budget) {
      EXPECT_GE(e.estimate, 0) << e.part;
      EXPECT_FALSE(e.basis.empty()) << e.part;
      sum += e.estimate;
    }
    EXPECT_DOUBLE_EQ(plan->error_budget_total, sum);
    // The render's own estimate stays within the plan's budget, or warns.
    if (r.warnings.empty()) {
      EXPECT_LE(r.estimated_error, plan->error_budget_total * (1 + 1e-9));
    }
  }
}

// The render takes the plan's choices rather than making them again: a
// plan whose choice is changed is rendered by the changed one.
TEST(Plan, TheRenderTakesThePlansChoices) {
  const SceneDesc s = Scene(Slit{100e-6}, 0.05, {4e-3, 0, 256, 1});
  StatusOr<RenderPlan> plan = PlanScene(s);
  ASSERT_TRUE(plan.ok()) << plan.status();
  ASSERT_FALSE(plan->decisions.empty());
  ASSERT_NE(plan->diagnostics.method, Method::kAngularSpectrum);
  for (TapedDecision& d : plan->decisions) {
    d.choice.method = Method::kAngularSpectrum;
    d.choice.reason = "changed in the plan";
  }
  StatusOr<RenderedImage> img = RenderPlanned(s, *plan);
  ASSERT_TRUE(img.ok()) << img.status();
  EXPECT_EQ(img->diagnostics.method, Method::kAngularSpectrum) << img->diagnostics.reason;
  EXPECT_NE(img->diagnostics.reason.find("changed in the plan"), std::string::npos)
      << img->diagnostics.reason;
  EXPECT_EQ(img->diagnostics.plan_decisions_taken, static_cast<int>(plan->decisions.size()));
  EXPECT_EQ(img->diagnostics.decisions_made_at_render, 0);
  // Rendered without a plan: its own choice, none counted.
  StatusOr<RenderedImage> own = RenderScene(s);
  ASSERT_TRUE(own.ok()) << own.status();
  EXPECT_EQ(own->diagnostics.method, plan->diagnostics.method);
  EXPECT_EQ(own->diagnostics.plan_decisions_taken, -1);
}

// A product of WDF lines whose rendered lines sum over the tolerance is
// rendered again exactly, as FRESNEL's is. (The up-front sum sends such a
// scene to the exact solver at once; a plan whose lines' estimates are
// changed to small ones reaches the product, and the check after it.)
TEST(Plan, AProductOfWdfLinesRenderedOverTheToleranceIsRenderedAgainExactly) {
  const SceneDesc s = Scene(RectAperture{200e-6, 200e-6}, 3e-3, {1e-3, 1e-3, 100, 100});
  StatusOr<RenderPlan> plan = PlanScene(s);
  ASSERT_TRUE(plan.ok()) << plan.status();
  ASSERT_EQ(plan->diagnostics.method, Method::kAngularSpectrum) << plan->diagnostics.reason;
  ASSERT_FALSE(plan->decisions.empty());
  // Each line's choice WDF, its estimate 1e-3: the product. (The changed
  // choice sends the render to the product at samplingFactor 1, where the
  // plan had gone to the ladder's 0.5: the square's two lines share one
  // key, taken there twice, after the first look's two.)
  TapedDecision changed = plan->decisions.front();
  changed.choice.method = Method::kWdf;
  changed.choice.estimated_error = 1e-3;
  changed.choice.reason = "changed in the plan";
  plan->decisions.assign(4, changed);
  StatusOr<RenderedImage> img = RenderPlanned(s, *plan);
  ASSERT_TRUE(img.ok()) << img.status();
  const RenderDiagnostics& d = img->diagnostics;
  EXPECT_EQ(d.method, Method::kAngularSpectrum) << d.reason;
  EXPECT_EQ(d.dimension, Dimension::k2D);
  EXPECT_NE(d.reason.find("its lines' summed) is over the tolerance"), std::string::npos)
      << d.reason;
  EXPECT_LE(d.estimated_error, s.tolerance);
  EXPECT_EQ(d.plan_decisions_taken, 4);
  EXPECT_EQ(d.decisions_made_at_render, 0);
}

// An explicit WDF in white light projected by its slices: the plan takes
// the slices' paraxial estimate and lists their landing check, which the
// render measures (0.0028 here); the plan had budgeted the exact-ray
// estimate alone (0.001) under the render's 0.0028, unwarned.
TEST(Plan, BudgetsTheWdfSlicesLandingCheck) {
  SceneDesc s =
      Scene(AmplitudeGrating{.period = 10e-6, .width = 100e-6}, 20e-3, {3.2e-3, 0, 800, 1});
  s.spectrum = Illuminant{IlluminantName::kD65, 400e-9, 700e-9, 30};
  s.method = Method::kWdf;
  StatusOr<RenderPlan> plan = PlanScene(s);
  ASSERT_TRUE(plan.ok()) << plan.status();
  bool listed = false;
  for (const std::string& c : plan->checks)
    listed = listed || c.find("paraxial rays' landing") != std::string::npos;
  EXPECT_TRUE(listed);
  StatusOr<RenderedImage> img = RenderPlanned(s, *plan);
  ASSERT_TRUE(img.ok()) << img.status();
  const RenderDiagnostics& d = img->diagnostics;
  ASSERT_NE(d.reason.find("projection-slice"), std::string::npos) << d.reason;
  EXPECT_EQ(plan->diagnostics.error_basis.substr(0, 40), d.error_basis.substr(0, 40));
  EXPECT_GT(d.estimated_error, plan->predicted_error);  // the landing, measured
  EXPECT_TRUE(d.warnings.empty());
  EXPECT_LE(d.estimated_error, plan->error_budget_total);
}

// A choice's key holds what the choice reads: a line that differs in any
// of it is decided again, not given another line's choice.
TEST(Plan, AChoiceIsTakenOnlyForTheLineItWasMadeFor) {
  LineScene line;
  line.grating = Slit{100e-6};
  line.distance = 0.05;
  line.sensor = Grid1D::Symmetric(256, 4e-3 / 256);
  const std::string key = LineDecisionKey(line);
  std::vector<LineScene> others(12, line);
  others[0].grating = Slit{101e-6};
  others[1].distance = 0.051;
  others[2].sensor = Grid1D::Symmetric(257, 4e-3 / 256);
  others[3].spectrum = Spectrum{{551e-9}, {1}};
  others[4].tolerance = 0.02;
  others[5].sampling_factor = 0.5;
  others[6].sum_is_output = true;
  others[7].source = PointSource{0, 0, 0.1};
  others[8].elements = {LensElement{0.05}};
  others[9].mapping = RayMapping::kParaxial;
  others[10].paraxial_preference = Method::kWdf;
  others[11].method = Method::kFresnel;
  for (std::size_t i = 0; i < others.size(); ++i)
    EXPECT_NE(LineDecisionKey(others[i]), key) << i;
  int decided = 0;
  auto decide = [&](const PreparedWdfStore*) {
    ++decided;
    return StatusOr<MethodChoice>(MethodChoice{});
  };
  DecisionTape tape({{key, MethodChoice{}, {}}});
  ASSERT_TRUE(tape.Decide(LineDecisionKey(others[1]), nullptr, decide).ok());
  ASSERT_TRUE(tape.Decide(key, nullptr, decide).ok());
  ASSERT_TRUE(tape.Decide(key, nullptr, decide).ok());  // each recorded choice once
  EXPECT_EQ(decided, 2);
  EXPECT_EQ(tape.taken(), 1);
  EXPECT_EQ(tape.made(), 2);
}

// A store that holds what it is told to.
class HoldingStore final : public PreparedWdfStore {
 public:
  Found GetOrCompute(const std::string&, const std::function<ShearableWdf()>&) override {
    return {};
  }
  bool Holds(const std::string& key) const override { return keys.contains(key); }
  std::set<std::string> keys;
};

// A choice rests on what the cache held when it was made (a WDF it holds
// is weighed warm): where the cache's answer has changed by the render
// (another render filled it), the choice is made again, not taken.
TEST(Plan, AChoiceIsMadeAgainWhereTheCacheItWeighedHasChanged) {
  HoldingStore store;
  auto decide = [](const PreparedWdfStore* asked) {
    MethodChoice c;
    c.method = asked->Holds("the WDF") ? Method::kWdf : Method::kFresnel;
    return StatusOr<MethodChoice>(c);
  };
  DecisionTape recording;
  ASSERT_EQ(recording.Decide("line", &store, decide)->method, Method::kFresnel);
  const std::vector<TapedDecision> plan = recording.decisions();
  ASSERT_EQ(plan.size(), 1u);
  ASSERT_EQ(plan[0].held.size(), 1u);  // what it asked, and was told
  {
    DecisionTape unchanged(plan);
    EXPECT_EQ(unchanged.Decide("line", &store, decide)->method, Method::kFresnel);
    EXPECT_EQ(unchanged.taken(), 1);
  }
  store.keys.insert("the WDF");
  DecisionTape changed(plan);
  EXPECT_EQ(changed.Decide("line", &store, decide)->method, Method::kWdf);
  EXPECT_EQ(changed.taken(), 0);
  EXPECT_EQ(changed.made(), 1);
}

// The same through a render: a plan made with the cache cold (FRESNEL over
// the extended source's points), rendered after a WDF render filled it,
// takes the WDF it finds warm, as a render deciding for itself does, and
// counts that choice as made at render.
TEST(Plan, ARenderFromAColdPlanWeighsTheCacheItFinds) {
  SceneDesc s = Scene(AmplitudeGrating{.period = 50e-6, .width = 2e-3}, 0.5, {5e-3, 0, 1024, 1});
  s.source = ExtendedSource{4e-3, 1.0};
  s.spectrum = WavelengthList{{500e-9}, {}};
  MemoryWdfStore store;
  RenderOptions o;
  o.threads = 1;
  o.store = &store;
  StatusOr<RenderPlan> cold = PlanScene(s, o);
  ASSERT_TRUE(cold.ok()) << cold.status();
  ASSERT_EQ(cold->diagnostics.method, Method::kFresnel) << cold->diagnostics.reason;
  SceneDesc by_wdf = s;
  by_wdf.method = Method::kWdf;
  ASSERT_TRUE(RenderScene(by_wdf, o).ok());
  StatusOr<RenderedImage> img = RenderPlanned(s, *cold, o);
  ASSERT_TRUE(img.ok()) << img.status();
  EXPECT_EQ(img->diagnostics.method, Method::kWdf) << img->diagnostics.reason;
  EXPECT_GE(img->diagnostics.decisions_made_at_render, 1);
  EXPECT_LT(img->diagnostics.plan_decisions_taken, static_cast<int>(cold->decisions.size()));
  StatusOr<RenderedImage> own = RenderScene(s, o);
  ASSERT_TRUE(own.ok()) << own.status();
  EXPECT_EQ(own->pixels, img->pixels);
}

// Where AUTO's WDF is over its limit and FRESNEL's own check is predicted
// to flag the scene, the exact solver is taken at once: the white light
// grating example had been planned and rendered by FRESNEL, flagged, and
// rendered again by ANGULAR_SPECTRUM (its plan 6x over the time).
TEST(Plan, TakesTheExactSolverWhereFresnelWouldBeFlagged) {
  const SceneDesc s = WhiteLightGratingWide();
  RenderOptions o;
  o.threads = 1;
  StatusOr<RenderPlan> plan = PlanScene(s, o);
  ASSERT_TRUE(plan.ok()) << plan.status();
  EXPECT_EQ(plan->diagnostics.method, Method::kAngularSpectrum) << plan->diagnostics.reason;
  EXPECT_NE(plan->diagnostics.reason.find("FRESNEL's own check would flag it"), std::string::npos)
      << plan->diagnostics.reason;
  StatusOr<RenderedImage> img = RenderScene(s, o);
  ASSERT_TRUE(img.ok()) << img.status();
  EXPECT_EQ(img->diagnostics.method, Method::kAngularSpectrum);
  EXPECT_EQ(img->diagnostics.reason.find("re-rendered"), std::string::npos)
      << img->diagnostics.reason;
  EXPECT_LE(img->diagnostics.estimated_error, s.tolerance);
}

// The ladder's comparison renders skip FRESNEL's own check (their pixels
// alone are read), and the plan prices them so: a slit at N = 50 by
// FRESNEL, whose check sums every pixel (0.034 s), its comparisons 1e-4 s.
TEST(Plan, PricesTheLaddersComparisonsWithoutFresnelsCheck) {
  const double w = 100e-6, lambda = 550e-9, z = w * w / (4 * lambda * 50);
  SceneDesc s = Scene(Slit{w}, z, {1.5 * w + 6 * lambda * z / w, 0, 512, 1});
  s.spectrum = WavelengthList{{lambda}, {}};
  s.method = Method::kFresnel;
  StatusOr<RenderPlan> plan = PlanScene(s);
  ASSERT_TRUE(plan.ok()) << plan.status();
  ASSERT_EQ(plan->passes.size(), 3u);  // the render, its comparisons at 1/2 and 3/4
  for (std::size_t i = 1; i < plan->passes.size(); ++i) {
    EXPECT_LT(plan->passes[i].sampling_factor, 1.0);
    EXPECT_LT(plan->passes[i].seconds, 0.1 * plan->passes[0].seconds) << i;
  }
}

// AUTO's plan for a product whose lines' summed estimate is over the
// tolerance: the exact solver at once, its reason naming the sum, within
// the tolerance.
void ExpectPlannedExactForTheSum(const SceneDesc& s) {
  StatusOr<RenderPlan> automatic = PlanScene(s);
  ASSERT_TRUE(automatic.ok()) << automatic.status();
  EXPECT_EQ(automatic->diagnostics.method, Method::kAngularSpectrum)
      << automatic->diagnostics.reason;
  EXPECT_NE(automatic->diagnostics.reason.find("a product's error is their sum"),
            std::string::npos)
      << automatic->diagnostics.reason;
  EXPECT_LE(automatic->error_budget_total, s.tolerance * (1 + 1e-9));
}

// A 0.2 mm square 3 mm away: FRESNEL's estimate is 0.0053 along each
// axis, within the tolerance, but a product's error is the sum of its
// lines' (0.011): AUTO takes the exact solver at once (it had rendered
// the product, found the sum over, and rendered again exactly).
TEST(Plan, TakesTheExactSolverWhereAProductsLinesSumOverTheTolerance) {
  SceneDesc s = Scene(RectAperture{200e-6, 200e-6}, 3e-3, {1e-3, 1e-3, 100, 100});
  StatusOr<RenderPlan> fresnel = PlanScene([&] {
    SceneDesc f = s;
    f.method = Method::kFresnel;
    return f;
  }());
  ASSERT_TRUE(fresnel.ok()) << fresnel.status();
  EXPECT_EQ(fresnel->diagnostics.dimension, Dimension::kSeparable);
  EXPECT_GT(fresnel->diagnostics.estimated_error, s.tolerance);
  EXPECT_NE(fresnel->diagnostics.error_basis.find("the sum of its lines'"), std::string::npos)
      << fresnel->diagnostics.error_basis;
  ExpectPlannedExactForTheSum(s);
}

// The same square in white light (30 D65 wavelengths): each
// line takes the achromatic WDF (FRESNEL priced with its own check), 0.0072
// off by its estimate, so the product's 0.014. Such a product had skipped
// the sum (FRESNEL's only) and come back over the tolerance, warned that no
// method AUTO has meets it.
TEST(Plan, TakesTheExactSolverWhereAProductOfWdfLinesSumsOverTheTolerance) {
  SceneDesc s = Scene(RectAperture{200e-6, 200e-6}, 3e-3, {1e-3, 1e-3, 100, 100});
  s.spectrum = Illuminant{IlluminantName::kD65, 400e-9, 700e-9, 30};
  LineScene line;
  line.grating = Slit{200e-6};
  line.distance = s.distance;
  line.sensor = Grid1D::Symmetric(100, 1e-3 / 100);
  line.spectrum = *MakeSpectrum(Illuminant{IlluminantName::kD65, 400e-9, 700e-9, 30});
  line.sum_is_output = true;
  const StatusOr<MethodChoice> each = ChooseLineMethod(line);
  ASSERT_TRUE(each.ok()) << each.status();
  ASSERT_EQ(each->method, Method::kWdf) << each->reason;
  ASSERT_LE(each->estimated_error, s.tolerance);
  ExpectPlannedExactForTheSum(s);
}

TEST(Plan, ListsTheLaddersCheckAsAPassAndItsBound) {
  SceneDesc s = Scene(CircularAperture{50e-6}, 2e-3, {240e-6, 240e-6, 96, 96});
  s.method = Method::kAngularSpectrum;
  StatusOr<RenderPlan> plan = PlanScene(s);
  ASSERT_TRUE(plan.ok()) << plan.status();
  // Half the rule's sampling, checked at a quarter; up to two doublings.
  ASSERT_EQ(plan->passes.size(), 2u);
  EXPECT_EQ(plan->passes[0].sampling_factor, 0.5);
  EXPECT_EQ(plan->passes[1].sampling_factor, 0.25);
  EXPECT_LT(plan->passes[1].samples_x, plan->passes[0].samples_x);
  EXPECT_EQ(plan->diagnostics.ladder_refinements, 2);
  EXPECT_GT(plan->predicted_max_seconds, 10 * plan->predicted_seconds);
  // The nominal sampling figure, and what the ladder may accept of the rest.
  ASSERT_EQ(plan->error_budget.size(), 2u);
  EXPECT_EQ(plan->error_budget[0].part, "sampling");
  EXPECT_FALSE(plan->error_budget[0].measured);
  EXPECT_EQ(plan->error_budget[1].part, "checked at render");
  EXPECT_TRUE(plan->error_budget[1].measured);
  EXPECT_DOUBLE_EQ(plan->error_budget_total, s.tolerance);
  ASSERT_FALSE(plan->checks.empty());
  EXPECT_NE(plan->checks.front().find("convergence ladder"), std::string::npos);
  // A samplingFactor the scene gives is taken as given: one pass, no ladder.
  s.sampling_factor_given = true;
  plan = PlanScene(s);
  ASSERT_TRUE(plan.ok()) << plan.status();
  EXPECT_EQ(plan->passes.size(), 1u);
  EXPECT_EQ(plan->passes[0].sampling_factor, 1.0);
  EXPECT_EQ(plan->diagnostics.ladder_refinements, 0);
  EXPECT_EQ(plan->predicted_max_seconds, plan->predicted_seconds);
}

// The dry run leaves a cache as it found it: a WDF it would prepare is
// neither made nor loaded (the render then makes it).
TEST(Plan, PreparesNothing) {
  SceneDesc s = Scene(Slit{100e-6}, 5e-3, {1e-3, 0, 256, 1});
  s.method = Method::kWdf;
  MemoryWdfStore store;
  RenderOptions o;
  o.store = &store;
  StatusOr<RenderPlan> plan = PlanScene(s, o);
  ASSERT_TRUE(plan.ok()) << plan.status();
  EXPECT_EQ(plan->diagnostics.method, Method::kWdf);
  EXPECT_GT(plan->passes.front().bytes, 0);  // the WDF's band it would hold
  EXPECT_EQ(store.size(), 0u);
  EXPECT_TRUE(plan->diagnostics.store_uses.empty());
  ASSERT_TRUE(RenderScene(s, o).ok());
  EXPECT_GT(store.size(), 0u);
}

// What the render refuses before any work, the plan refuses alike.
TEST(Plan, RefusesWhatTheRenderRefuses) {
  SceneDesc bad = Scene(Slit{100e-6}, 0.05, {4e-3, 0, 0, 1});
  const StatusOr<RenderPlan> plan = PlanScene(bad);
  const StatusOr<RenderedImage> img = RenderScene(bad);
  ASSERT_FALSE(plan.ok());
  ASSERT_FALSE(img.ok());
  EXPECT_EQ(plan.status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(plan.status().message(), img.status().message());
  // Over a window limit the server sets: RESOURCE_EXHAUSTED naming it.
  SceneDesc big = Scene(CircularAperture{1e-3}, 5e-3, {3e-3, 3e-3, 256, 256});
  big.method = Method::kAngularSpectrum;
  big.sampling_factor_given = true;
  RenderOptions o;
  o.limits.max_window_samples = 1 << 16;
  const StatusOr<RenderPlan> over = PlanScene(big, o);
  ASSERT_FALSE(over.ok());
  EXPECT_EQ(over.status().code(), StatusCode::kResourceExhausted);
  EXPECT_NE(over.status().message().find("limit"), std::string::npos) << over.status();
  // The solvers' own limits, checked by the plan as the solver checks them:
  // ANGULAR_SPECTRUM's window, the direct sum's terms, the low-rank
  // factoring's bytes.
  struct Case {
    const char* name;
    SceneDesc scene;
    RenderOptions options;
  };
  std::vector<Case> cases;
  {
    Case c{"the angular spectrum's window",
           Scene(CircularAperture{50e-6}, 2e-3, {3e-3, 3e-3, 64, 64}),
           {}};
    c.scene.method = Method::kAngularSpectrum;
    c.options.limits.max_window_samples = 1 << 20;
    cases.push_back(c);
  }
  {
    Case c{"the direct sum's terms",
           Scene(CircularAperture{0.5e-3}, 0.01, {3e-3, 3e-3, 2048, 2048}),
           {}};
    c.scene.method = Method::kRayleighSommerfeld;
    c.scene.sampling_factor_given = true;
    cases.push_back(c);
  }
  {
    Case c{"the factoring's bytes",
           Scene(Pinholes{20e-6, {{-30e-6, 0}, {30e-6, 0}}}, 5e-3, {400e-6, 400e-6, 32, 32}),
           {}};
    c.scene.method = Method::kWdf;
    c.scene.sampling_factor_given = true;
    c.options.limits.max_wdf_bytes = 20000;
    cases.push_back(c);
  }
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    const StatusOr<RenderPlan> p = PlanScene(c.scene, c.options);
    const StatusOr<RenderedImage> r = RenderScene(c.scene, c.options);
    ASSERT_FALSE(r.ok());
    ASSERT_FALSE(p.ok()) << "planned " << MethodName(p->diagnostics.method)
                         << "; the render: " << r.status();
    EXPECT_EQ(p.status().code(), StatusCode::kResourceExhausted) << p.status();
    EXPECT_EQ(p.status().code(), r.status().code()) << r.status();
  }
}

// The AUTO case (a 0.5 mm disk at 1 cm on a 3 mm, 256 x 256
// sensor): FRESNEL's choice rests on a check only the result can make, and
// the plan says so (the render then takes ANGULAR_SPECTRUM: render_ladder_test).
TEST(Plan, SaysWhichCheckMayChangeIt) {
  const SceneDesc s = Scene(CircularAperture{0.5e-3}, 0.01, {3e-3, 3e-3, 256, 256});
  StatusOr<RenderPlan> plan = PlanScene(s);
  ASSERT_TRUE(plan.ok()) << plan.status();
  EXPECT_EQ(plan->diagnostics.method, Method::kFresnel);
  bool landing = false;
  for (const std::string& c : plan->checks)
    landing = landing || c.find("landing-error check") != std::string::npos;
  EXPECT_TRUE(landing);
  EXPECT_GT(plan->predicted_max_seconds, plan->predicted_seconds);
}

}  // namespace
}  // namespace fringe

namespace fringe {
namespace {

// One overall bar over the ladder's passes (issue 20: the bar had reached
// 100 % and started again for the check).
TEST(PassProgress, OneBarOverThePassesWeighedByThePlan) {
  RenderPlan plan;
  plan.passes.resize(2);
  plan.passes[0].seconds = 3;  // the render
  plan.passes[1].seconds = 1;  // its check at half the sampling
  std::vector<std::pair<std::string, double>> seen;
  PassProgress progress(&plan, [&](const std::string& s, double f) { seen.emplace_back(s, f); });
  for (int pass = 0; pass < 3; ++pass) {  // a third: a doubling the plan only bounded
    progress("plan", 0);
    progress("render", 0.5);
    progress("compose", 1);
  }
  ASSERT_EQ(seen.size(), 9u);
  EXPECT_EQ(seen[0].first, "plan (pass 1 of 2)");
  EXPECT_DOUBLE_EQ(seen[1].second, 0.375);  // half of the first pass's 3 / 4
  EXPECT_DOUBLE_EQ(seen[2].second, 0.75);
  EXPECT_EQ(seen[4].first, "render (pass 2 of 2)");
  EXPECT_DOUBLE_EQ(seen[4].second, 0.875);
  EXPECT_DOUBLE_EQ(seen[5].second, 1.0);  // no check may add a pass: the bar is full
  EXPECT_EQ(seen[7].first, "render (pass 3 of 3)");
  for (std::size_t i = 1; i < seen.size(); ++i) EXPECT_GE(seen[i].second, seen[i - 1].second) << i;
  EXPECT_LE(seen.back().second, 1.0);
  // Where a check may add passes, the planned ones leave room for them: a
  // doubling the ladder adds still moves the bar, and it stays below 1.
  plan.diagnostics.ladder_refinements = 2;
  seen.clear();
  PassProgress laddered(&plan, [&](const std::string& s, double f) { seen.emplace_back(s, f); });
  for (int pass = 0; pass < 3; ++pass) {
    laddered("plan", 0);
    laddered("render", 0.5);
    laddered("compose", 1);
  }
  ASSERT_EQ(seen.size(), 9u);
  EXPECT_DOUBLE_EQ(seen[5].second, 0.9);
  EXPECT_DOUBLE_EQ(seen[7].second, 0.925);  // a quarter of the last tenth
  EXPECT_DOUBLE_EQ(seen[8].second, 0.95);
  for (std::size_t i = 1; i < seen.size(); ++i) EXPECT_GE(seen[i].second, seen[i - 1].second) << i;
  // Without a plan: one pass, the stage as it came.
  std::vector<std::pair<std::string, double>> plain;
  PassProgress one(nullptr, [&](const std::string& s, double f) { plain.emplace_back(s, f); });
  one("plan", 0);
  one("render", 0.4);
  ASSERT_EQ(plain.size(), 2u);
  EXPECT_EQ(plain[1].first, "render");
  EXPECT_DOUBLE_EQ(plain[1].second, 0.36);  // 0.4 of the 0.9 a first pass fills
}

}  // namespace
}  // namespace fringe
