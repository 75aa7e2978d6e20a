#include "fringe/wave/fft.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>
#include <thread>
#include <vector>

namespace fringe {
namespace {

TEST(Fft, ForwardOfAToneIsADelta) {
  const int n = 48;
  AlignedVector<Complex> a(n);
  for (int i = 0; i < n; ++i) a[i] = std::polar(1.0, 2 * std::numbers::pi * 5 * i / n);
  FftPlan::Get1D(n, FftDirection::kForward).Execute(a.data());
  for (int k = 0; k < n; ++k) EXPECT_NEAR(std::abs(a[k]), k == 5 ? n : 0.0, 1e-11) << k;
}

TEST(Fft, RoundTripScalesBySize) {
  const int nx = 12, ny = 10;
  AlignedVector<Complex> a(nx * ny), b(nx * ny), c(nx * ny);
  for (int i = 0; i < nx * ny; ++i) a[i] = Complex(std::sin(i), std::cos(3.0 * i));
  FftPlan::Get2D(nx, ny, FftDirection::kForward).Execute(a.data(), b.data());
  FftPlan::Get2D(nx, ny, FftDirection::kBackward).Execute(b.data(), c.data());
  for (int i = 0; i < nx * ny; ++i) EXPECT_NEAR(std::abs(c[i] / double(nx * ny) - a[i]), 0, 1e-13);
}

TEST(Fft, PlansAreMadeOnceAndSharedAcrossThreads) {
  const FftPlan* first = &FftPlan::Get1D(1000, FftDirection::kForward);
  const auto made = FftPlansCreated();
  std::vector<const FftPlan*> seen(8);
  {
    std::vector<std::jthread> threads;
    for (int t = 0; t < 8; ++t) {
      threads.emplace_back(
          [&seen, t] { seen[t] = &FftPlan::Get1D(1000 + (t % 2) * 24, FftDirection::kForward); });
    }
  }
  EXPECT_EQ(seen[0], first);
  EXPECT_EQ(seen[2], first);
  EXPECT_EQ(seen[1], seen[3]);
  EXPECT_EQ(FftPlansCreated(), made + 2);  // only the 1024 plan pair is new
}

TEST(Fft, ConcurrentExecutionIsCorrect) {
  const int n = 256;
  const FftPlan& plan = FftPlan::Get1D(n, FftDirection::kForward);
  std::vector<double> errors(4, 0);
  {
    std::vector<std::jthread> threads;
    for (int t = 0; t < 4; ++t) {
      threads.emplace_back([&, t] {
        for (int rep = 0; rep < 50; ++rep) {
          AlignedVector<Complex> a(n, Complex(0));
          a[t + 1] = 1;  // a delta at t+1: a pure tone out
          plan.Execute(a.data());
          for (int k = 0; k < n; ++k) {
            errors[t] =
                std::max(errors[t],
                         std::abs(a[k] - std::polar(1.0, -2 * std::numbers::pi * (t + 1) * k / n)));
          }
        }
      });
    }
  }
  for (double e : errors) EXPECT_LT(e, 1e-12);
}

}  // namespace
}  // namespace fringe

namespace fringe {
namespace {

TEST(FftWisdom, SavesAndLoadsAndRefusesWhatIsNotWisdom) {
  // Wisdom is what measuring found (the suite otherwise plans by estimate).
  SetFftPlanningEffort(FftEffort::kMeasure);
  (void)FftPlan::Get1D(360, FftDirection::kForward);
  SetFftPlanningEffort(FftEffort::kEstimate);
  const std::string path = ::testing::TempDir() + "/fringe-wisdom-" + std::to_string(getpid());
  ASSERT_TRUE(SaveFftWisdom(path).ok());
  std::FILE* f = std::fopen(path.c_str(), "r");
  ASSERT_NE(f, nullptr);
  char head[16] = {};
  EXPECT_GT(std::fread(head, 1, sizeof head - 1, f), 0u);
  std::fclose(f);
  EXPECT_NE(std::string(head).find("fftw"), std::string::npos);
  auto loaded = LoadFftWisdom(path);
  ASSERT_TRUE(loaded.ok()) << loaded.status();
  EXPECT_TRUE(*loaded);
  auto missing = LoadFftWisdom(path + ".absent");
  ASSERT_TRUE(missing.ok());
  EXPECT_FALSE(*missing);
  f = std::fopen(path.c_str(), "w");
  std::fputs("not wisdom\n", f);
  std::fclose(f);
  EXPECT_EQ(LoadFftWisdom(path).status().code(), StatusCode::kInvalidArgument);
  std::remove(path.c_str());
}

}  // namespace
}  // namespace fringe
