// Seeded random batteries (issue 18). Line scenes: slits, double slits,
// amplitude and phase gratings under normal and tilted plane waves and
// point sources, Fresnel numbers 0.03-30, sensors reaching up to 38
// degrees, AUTO against RAYLEIGH_SOMMERFELD at four times the sampling. 2D
// scenes: rectangles, disks, pinhole pairs and crossed gratings in the same
// regimes on 10-20 pixels per axis, against RAYLEIGH_SOMMERFELD at the
// rule's sampling. Each counts the renders over the tolerance that neither
// warn nor report an estimate reaching the true error ("silent"; the goal is
// none), and those whose true error is beyond the dry run's budget.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>

#include "fringe/base/relative_l2.h"
#include "fringe/planning/plan.h"
#include "fringe/render/render.h"

namespace fringe {
namespace {

struct Drawn {
  SceneDesc scene;
  std::string what;
  double fresnel_number = 0;  // as drawn
};

Drawn DrawLineScene(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(0, 1);
  auto log_uniform = [&](double a, double b) { return a * std::pow(b / a, u(rng)); };
  Drawn d;
  SceneDesc& s = d.scene;
  const double lambda = 550e-9;
  s.spectrum = WavelengthList{{lambda}, {}};
  double width = 0;
  const int kind = static_cast<int>(u(rng) * 5);
  if (kind == 1) {
    const double w = log_uniform(3e-6, 30e-6), sep = w * log_uniform(2.5, 8);
    s.grating = DoubleSlit{w, sep};
    width = sep + w;
    d.what = "double slit";
  } else if (kind == 2 || kind == 3) {
    const double period = log_uniform(4e-6, 50e-6);
    width = period * std::round(log_uniform(4, 20));
    if (kind == 2) {
      s.grating = AmplitudeGrating{.period = period, .width = width};
      d.what = "amplitude grating";
    } else {
      s.grating = PhaseGrating{.period = period, .phase_depth = u(rng) * 3.14, .width = width};
      d.what = "phase grating";
    }
  } else {
    width = log_uniform(5e-6, 200e-6);
    s.grating = Slit{width};
    d.what = "slit";
  }
  const double n = log_uniform(0.03, 30);
  s.distance = width * width / (4 * lambda * n);
  if (u(rng) < 0.3) {
    s.source = PlaneWave{.angle_x = u(rng) * 0.15};
    d.what += ", tilted";
  } else if (u(rng) < 0.2) {
    s.source = PointSource{0, 0, s.distance * log_uniform(2, 50)};
    d.what += ", point source";
  }
  const double theta = log_uniform(0.005, 0.78);
  const double half = std::max(width, s.distance * std::tan(theta));
  s.sensor = {2 * half, 0, 64 + static_cast<int>(u(rng) * 192), 1, false};
  d.what += " at N = " + std::to_string(n) + ", sensor to " + std::to_string(theta) + " rad";
  return d;
}

// A 2D scene: rectangles, disks, two pinholes and crossed gratings, the
// same regimes as the line scenes on a few pixels per axis (the exact
// reference is a direct sum over them).
Drawn Draw2DScene(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(0, 1);
  auto log_uniform = [&](double a, double b) { return a * std::pow(b / a, u(rng)); };
  Drawn d;
  SceneDesc& s = d.scene;
  const double lambda = 550e-9;
  s.spectrum = WavelengthList{{lambda}, {}};
  double width = 0;
  const int kind = static_cast<int>(u(rng) * 4);
  if (kind == 1) {
    width = log_uniform(5e-6, 100e-6);
    s.grating = CircularAperture{width};
    d.what = "disk";
  } else if (kind == 2) {
    const double dia = log_uniform(3e-6, 20e-6), sep = dia * log_uniform(2, 6);
    s.grating = Pinholes{dia, {{-sep / 2, 0}, {sep / 2, 0}}};
    width = sep + dia;
    d.what = "pinholes";
  } else if (kind == 3) {
    const double period = log_uniform(5e-6, 20e-6);
    width = period * std::round(log_uniform(3, 5));
    s.grating = AmplitudeGrating{
        .period = period, .width = width, .height = width, .orientation = Orientation::kXY};
    d.what = "crossed grating";
  } else {
    width = log_uniform(5e-6, 100e-6);
    s.grating = RectAperture{width, width * log_uniform(0.3, 1)};
    d.what = "rectangle";
  }
  const double n = log_uniform(0.03, 30);
  d.fresnel_number = n;
  s.distance = width * width / (4 * lambda * n);
  if (u(rng) < 0.3) {
    s.source = PlaneWave{.angle_x = u(rng) * 0.15, .angle_y = u(rng) * 0.05};
    d.what += ", tilted";
  } else if (u(rng) < 0.2) {
    s.source = PointSource{0, 0, s.distance * log_uniform(2, 50)};
    d.what += ", point source";
  }
  const double theta = log_uniform(0.005, 0.78);
  const double half = std::max(width, s.distance * std::tan(theta));
  const int pixels = 10 + static_cast<int>(u(rng) * 11);
  s.sensor = {2 * half, 2 * half, pixels, pixels, false};
  d.what += " at N = " + std::to_string(n) + ", sensor to " + std::to_string(theta) + " rad";
  return d;
}

bool Warned(const RenderDiagnostics& d) {
  for (const Warning& w : d.warnings) {
    // (The sensor's own aliasing and evanescent light are not words about
    // the estimate.)
    if (w.code == WarningCode::kEvanescentDropped) continue;
    if (w.code != WarningCode::kUndersampled || w.message.find("converged") != std::string::npos)
      return true;
  }
  return false;
}

// Whether a warning's advice (what follows its last ": " or "; ") names
// what the user can change: a scene field (SCENE.md) or a server flag.
bool AdviceNamesAField(const std::string& message) {
  const std::size_t colon = message.rfind(": "), semicolon = message.rfind("; ");
  const std::size_t at = std::max(colon == std::string::npos ? 0 : colon,
                                  semicolon == std::string::npos ? 0 : semicolon);
  const std::string advice = message.substr(at);
  for (const char* field : {"sensor.", "samplingFactor", "method to", "raise tolerance",
                            "change distance", "grating.", "spectrum.", "source.", "elements",
                            "--max-"}) {
    if (advice.find(field) != std::string::npos) return true;
  }
  return false;
}

// The counts a battery keeps.
struct Tally {
  int renders = 0, over = 0, silent = 0, beyond_budget = 0, replanned = 0;
  double worst = 0;  // of the true error to the estimate, over the silent ones
};

// Renders `d` by AUTO, plans it, and scores both against `exact`: over the
// tolerance, silent (neither warned nor estimated), beyond the plan's
// budget, rendered by another method than planned (a check at render).
void Score(const Drawn& d, const RenderedImage& exact, const RenderOptions& o,
           const std::string& where, Tally* t) {
  auto plan = PlanScene(d.scene, o);
  auto automatic = RenderScene(d.scene, o);
  ASSERT_TRUE(plan.ok()) << where << ", " << d.what << ": " << plan.status();
  ASSERT_TRUE(automatic.ok()) << where << ", " << d.what << ": " << automatic.status();
  ++t->renders;
  const RenderDiagnostics& diag = automatic->diagnostics;
  for (const Warning& w : diag.warnings) {
    EXPECT_TRUE(AdviceNamesAField(w.message))
        << where << ", " << d.what << ": " << WarningCodeName(w.code) << ": " << w.message;
  }
  const double error = RelativeL2(automatic->pixels, exact.pixels);
  t->replanned += plan->diagnostics.method != diag.method;
  if (error > plan->error_budget_total && !Warned(diag)) {
    ++t->beyond_budget;
    std::printf(
        "beyond the plan's budget: %s, %s: planned %s, rendered %s, budget %.2g, error %.2g\n",
        where.c_str(), d.what.c_str(), MethodName(plan->diagnostics.method),
        MethodName(diag.method), plan->error_budget_total, error);
  }
  if (error <= d.scene.tolerance) return;
  ++t->over;
  if (Warned(diag) || diag.estimated_error >= error) return;
  ++t->silent;
  t->worst = std::max(t->worst, error / std::max(diag.estimated_error, 1e-300));
  std::printf("silent: %s, %s: %s, estimate %.2g, error %.2g\n", where.c_str(), d.what.c_str(),
              MethodName(diag.method), diag.estimated_error, error);
}

void Print(const char* name, const Tally& t, int refused) {
  std::printf(
      "%s: %d renders (%d without a reference), %d over the tolerance, %d of them silent (worst "
      "true error / estimate %.3g); %d beyond their plan's error budget unwarned; %d rendered by "
      "another method than planned (a check at render)\n",
      name, t.renders, refused, t.over, t.silent, t.worst, t.beyond_budget, t.replanned);
}

TEST(Battery, LineScenesRarelyMissTheirToleranceSilently) {
  Tally t;
  for (unsigned seed = 1; seed <= 5; ++seed) {
    std::mt19937 rng(seed);
    for (int k = 0; k < 60; ++k) {
      Drawn d = DrawLineScene(rng);
      SceneDesc reference = d.scene;
      reference.method = Method::kRayleighSommerfeld;
      reference.sampling_factor = 4;
      reference.sampling_factor_given = true;
      RenderOptions o;
      o.threads = 1;
      auto exact = RenderScene(reference, o);
      ASSERT_TRUE(exact.ok()) << "seed " << seed << " scene " << k << " (" << d.what
                              << "): " << exact.status();
      Score(d, *exact, o, "seed " + std::to_string(seed) + " scene " + std::to_string(k), &t);
    }
  }
  Print("battery", t, 0);
  EXPECT_EQ(t.renders, 300);
  // None of 300 (2026-12-24; the goal). Seed 1 alone had had 3 before the
  // line ladder; 7 of 300 were left after it, 4 after spot checks where the
  // pixels are coarser than the fringes. The last four went with FRESNEL's
  // result measured against an exact sum on every pixel where that is
  // cheap (a point source at N = 2.4 had been 0.058 off under 0.0098;
  // amplitude gratings at N = 2.1 and 0.044, 0.011 and 0.027 under 0.0066
  // and 0.0053) and the line ladder's check on an offset grid (a tilted
  // phase grating 0.029 off under the nominal 1e-3): estimate_checks_test.cc.
  EXPECT_EQ(t.silent, 0);
  // The dry run's budget (plan.h) bounds the true error of every render
  // that does not warn (10 of 300 taken by another method than planned:
  // FRESNEL's checks at render).
  EXPECT_EQ(t.beyond_budget, 0);
}

TEST(Battery, TwoDimensionalScenesRarelyMissTheirToleranceSilently) {
  Tally t;
  int refused = 0;
  std::mt19937 rng(2026);
  for (int k = 0; k < 30; ++k) {
    Drawn d = Draw2DScene(rng);
    SceneDesc reference = d.scene;
    reference.method = Method::kRayleighSommerfeld;
    reference.sampling_factor = 1;
    reference.sampling_factor_given = true;
    RenderOptions o;
    o.threads = 1;
    // The reference's own plan says what it costs: a direct sum planned
    // over 1 s (the near field's N^2 terms) is left out, so the suite stays
    // quick (it runs under the sanitizers too).
    auto cost = PlanScene(reference, o);
    if (!cost.ok() || cost->predicted_seconds > 1.0) {
      ++refused;
      continue;
    }
    auto exact = RenderScene(reference, o);
    ASSERT_TRUE(exact.ok()) << d.what << ": " << exact.status();
    Score(d, *exact, o, "2D scene " + std::to_string(k), &t);
  }
  Print("battery 2D", t, refused);
  // Measured 2026-12-24: 28 renders (2 references planned over 1 s left
  // out), 5 over the tolerance, none silent. The last two had been a
  // crossed grating under a point source by FRESNEL at N = 0.042 (0.012
  // off, its lines' checks 0.0034: now the product is measured against the
  // exact 2D sum) and one at N = 12.9 by ANGULAR_SPECTRUM on the ladder on
  // 11 x 11 aliasing pixels (0.013 under a third of its check's change,
  // 0.0057: now aliasing sensors are checked on an offset grid too).
  EXPECT_GE(t.renders, 25);
  EXPECT_EQ(t.silent, 0);
  EXPECT_EQ(t.beyond_budget, 0);
}

}  // namespace
}  // namespace fringe
