// What a dry run decided, for the render to take rather than decide again.
//
// PlanScene records AUTO's line choices its dry run makes (each
// ChooseLineMethod, with its cost model, which AUTO's 2D choice combines)
// under a key holding everything of the line the choice reads, and the
// answers the WDF cache gave it (whether it holds a WDF the choice weighed
// warm). A render given the plan (RenderPlanned) replays them: a choice
// whose key the plan holds, and whose cache answers still hold, is taken
// from it, each recorded one once. One the plan has not seen (the held-out
// wavelengths rendered after all, each with the first ones' method), or
// whose cache answers changed (another render filled or emptied it), is
// decided there and counted, so the response says how much of the render
// the plan decided. What only the rendered data decides (the plan's
// `checks`: the low-rank WDF's forecast after factoring, FRESNEL's flagged
// re-render, the ladder's doublings) stays the render's; the low-rank
// forecast counts as made at render, the checks' changes say so in the
// reason.
#pragma once

#include <functional>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

#include "fringe/base/status.h"
#include "fringe/render/line_render.h"

namespace fringe {

struct TapedDecision {
  std::string key;  // LineDecisionKey of the line the choice was made for, and the store's presence
  MethodChoice choice;
  // What the choice asked the store (PreparedWdfStore::Holds) and was told.
  std::vector<std::pair<std::string, bool>> held;
};

class DecisionTape {
 public:
  // Records what Decide() decides.
  DecisionTape() = default;
  // Replays `decisions` (a plan's).
  explicit DecisionTape(std::vector<TapedDecision> decisions);

  // The choice for `key` with `store` (null: none): the plan's where it
  // holds one not yet taken whose store answers `store` still gives, else
  // `decide`'s, given a view of `store` that records what it is asked
  // (recorded when recording). Thread-safe.
  using Decider = std::function<StatusOr<MethodChoice>(const PreparedWdfStore* store)>;
  StatusOr<MethodChoice> Decide(const std::string& key, const PreparedWdfStore* store,
                                const Decider& decide);
  // A choice made at render that no plan records (the low-rank forecast).
  void CountMade();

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

// ChooseLineMethod through `tape` (none: decided there).
StatusOr<MethodChoice> ChooseLineMethodTaped(const LineScene& scene,
                                             const PreparedWdfStore* store, DecisionTape* tape);

}  // namespace fringe
