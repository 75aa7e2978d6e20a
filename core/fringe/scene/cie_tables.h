// Raw CIE tables (see cie_tables.cc for their sources). Use colour.h for
// interpolated access; these arrays are the data only.
#pragma once

namespace fringe::cie {

// CIE 1931 2-degree colour-matching functions, 360..830 nm in 1 nm steps.
inline constexpr int kCmfFirstNm = 360;
inline constexpr int kCmfStepNm = 1;
inline constexpr int kCmfCount = 471;
extern const double kCmfX[kCmfCount];
extern const double kCmfY[kCmfCount];
extern const double kCmfZ[kCmfCount];

// CIE daylight basis functions S0, S1, S2, 300..830 nm in 10 nm steps.
inline constexpr int kDaylightFirstNm = 300;
inline constexpr int kDaylightStepNm = 10;
inline constexpr int kDaylightCount = 54;
extern const double kDaylightS0[kDaylightCount];
extern const double kDaylightS1[kDaylightCount];
extern const double kDaylightS2[kDaylightCount];

}  // namespace fringe::cie
