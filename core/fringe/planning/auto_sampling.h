// AUTO's sampling: the convergence ladder over samplingFactor.
//
// A render at samplingFactor f is checked against one at f / 2 (a quarter of
// the cost in 2D) and, while that check fails, refined by doubling f. With
// band-limited transmittance samples the error falls at least 4x per
// doubling (measured 4-14x on the accuracy bench's exact solvers), so a
// change c between two renders puts the finer within c / 3 of converged: it
// is accepted when c / 3 is within the scene's tolerance, and c / 3 becomes
// the reported error estimate. Where three renders are at hand (a check at
// f / 4, taken before a doubling where c / 3 fails, or the renders of the
// climb) the observed order decides instead: Roache's grid convergence index
// 1.25 c / (r - 1), r the ratio of the last two changes held to [2, 8].
// Where the refinements run out (or the limits stop them) the last result
// comes back with an UNDERSAMPLED warning.
//
// AUTO runs it (render.cc) on sensors of a few pixels, whose slowest
// convergence the grid rule does not see, and for the exact solvers, starting
// at half the rule's sampling: the rule carries the WDF's half band, twice
// what a wave solver needs, and often that half already meets the tolerance.
#pragma once

#include <functional>
#include <string>

#include "fringe/render/render.h"

namespace fringe {

// What a ladder's render is for: a candidate the ladder may return, or a
// comparison whose pixels alone it reads (against half, a quarter or 3/4
// of a candidate's sampling), which may skip the solver's own checks of
// its result (FRESNEL's exact sums: up to 0.07 s a render, where a line
// renders in a millisecond).
enum class RenderRole { kCandidate, kComparison };

// Whether a render in `role` is a comparison, inside a render that is one
// already (`outer`): a candidate nested in a comparison stays one.
inline bool IsComparison(bool outer, RenderRole role) {
  return outer || role == RenderRole::kComparison;
}

// One render of the scene as given (its sampling_factor), without the ladder.
using RenderAt = std::function<StatusOr<RenderedImage>(const SceneDesc&, RenderRole)>;

// `img` is render(s). Checks it against s at half the sampling, then refines
// up to `refinements` doublings; `why` (why the ladder runs) goes into the
// diagnostics' reason. Errors: only CANCELLED from `render`; any other
// failed render keeps the result so far and warns.
// How the ladder checks. `offset`: each accepted sampling is also checked
// against 3/4 of it, a grid commensurate with neither (line renders, where
// a render costs milliseconds; and any render whose sensor's point samples
// alias, RenderDiagnostics::sensor_aliases): a tilted binary phase
// grating's edges had fallen alike on the grids of samplingFactor 1 and
// 1/2, which agreed to 8e-4 while both were 0.03 off.
struct LadderChecks {
  bool offset = false;
};

StatusOr<RenderedImage> ConvergeSampling(const SceneDesc& s, RenderedImage img, int refinements,
                                         const std::string& why, const RenderAt& render,
                                         LadderChecks checks = {});

}  // namespace fringe
