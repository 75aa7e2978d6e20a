// What a dry run decided, for the render to take rather than decide again.
//
// PlanScene records every method choice its dry run makes (each line's
// ChooseLineMethod, which AUTO's 2D choice combines) under a key holding
// everything the choice reads. A render given the plan (RenderPlanned)
// replays them: a choice whose key the plan holds is taken from it, each
// recorded one once; a key the plan has not seen (the render went where
// only its data could send it: a ladder's refinement, the held-out
// wavelengths rendered, an exact re-render) is decided there and counted,
// so the response says how much of the render the plan decided.
#pragma once

#include <functional>
#include <mutex>
#include <string>
#include <vector>

#include "fringe/base/status.h"
#include "fringe/render/line_render.h"

namespace fringe {

struct TapedDecision {
  std::string key;  // LineDecisionKey of the line the choice was made for
  MethodChoice choice;
};

class DecisionTape {
 public:
  // Records what Decide() decides.
  DecisionTape() = default;
  // Replays `decisions` (a plan's).
  explicit DecisionTape(std::vector<TapedDecision> decisions);

  // The choice for `key`: the plan's where it holds one not yet taken,
  // else `decide`'s (recorded when recording). Thread-safe.
  StatusOr<MethodChoice> Decide(const std::string& key,
                                const std::function<StatusOr<MethodChoice>()>& decide);

  std::vector<TapedDecision> decisions() const;  // what was recorded (or replayed)
  int taken() const;                             // replayed from the plan
  int made() const;                              // decided here

 private:
  mutable std::mutex mu_;
  bool replaying_ = false;
  std::vector<TapedDecision> decisions_;
  std::vector<bool> used_;
  int taken_ = 0, made_ = 0;
};

// Everything ChooseLineMethod reads of `scene`, canonically (the WDF
// store's spellings): grating, source, elements, every wavelength and
// weight, distance, sensor grid, method, tolerance, mapping, sampling
// factor, sum_is_output and paraxial_preference.
std::string LineDecisionKey(const LineScene& scene);

// ChooseLineMethod through `tape` (none: decided).
StatusOr<MethodChoice> ChooseLineMethodTaped(const LineScene& scene,
                                             const PreparedWdfStore* store, DecisionTape* tape);

}  // namespace fringe
