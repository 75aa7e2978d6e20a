#include "fringe/planning/decision_tape.h"

#include <memory>
#include <optional>
#include <utility>

#include "fringe/phase_space/wdf_projection.h"
#include "fringe/phase_space/wdf_store.h"

namespace fringe {
namespace {

// A store that answers Holds() from `inner` and keeps each question and
// answer: what a choice's cost model rested on. (A choice reads a store
// through a const pointer: Holds() alone; the rest is never called.)
class HoldsRecorder final : public PreparedWdfStore {
 public:
  explicit HoldsRecorder(const PreparedWdfStore* inner) : inner_(inner) {}
  Found GetOrCompute(const std::string& key,
                     const std::function<ShearableWdf()>& compute) override {
    (void)key;
    return {std::make_shared<const ShearableWdf>(compute()), StoreTier::kComputed};
  }
  bool Holds(const std::string& key) const override {
    const bool held = inner_->Holds(key);
    std::lock_guard<std::mutex> lock(mu_);
    asked_.emplace_back(key, held);
    return held;
  }
  std::vector<std::pair<std::string, bool>> asked() const {
    std::lock_guard<std::mutex> lock(mu_);
    return asked_;
  }

 private:
  const PreparedWdfStore* inner_;
  mutable std::mutex mu_;
  mutable std::vector<std::pair<std::string, bool>> asked_;
};

bool StillHeld(const std::vector<std::pair<std::string, bool>>& held,
               const PreparedWdfStore* store) {
  for (const auto& [key, answer] : held) {
    if ((store != nullptr && store->Holds(key)) != answer) return false;
  }
  return true;
}

}  // namespace

DecisionTape::DecisionTape(std::vector<TapedDecision> decisions)
    : replaying_(true), decisions_(std::move(decisions)), used_(decisions_.size(), false) {}

StatusOr<MethodChoice> DecisionTape::Decide(const std::string& key, const PreparedWdfStore* store,
                                            const Decider& decide) {
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (replaying_) {
      for (std::size_t i = 0; i < decisions_.size(); ++i) {
        if (!used_[i] && decisions_[i].key == key && StillHeld(decisions_[i].held, store)) {
          used_[i] = true;
          ++taken_;
          return decisions_[i].choice;
        }
      }
    }
  }
  // (Decided outside the lock: a choice may take milliseconds.)
  std::optional<HoldsRecorder> recorder;
  if (store != nullptr) recorder.emplace(store);
  StatusOr<MethodChoice> choice = decide(recorder ? &*recorder : nullptr);
  std::lock_guard<std::mutex> lock(mu_);
  ++made_;
  if (choice.ok() && !replaying_) {
    decisions_.push_back({key, *choice, recorder ? recorder->asked() : decltype(TapedDecision::held){}});
  }
  return choice;
}

void DecisionTape::CountMade() {
  std::lock_guard<std::mutex> lock(mu_);
  ++made_;
}

std::vector<TapedDecision> DecisionTape::decisions() const {
  std::lock_guard<std::mutex> lock(mu_);
  return decisions_;
}

int DecisionTape::taken() const {
  std::lock_guard<std::mutex> lock(mu_);
  return taken_;
}

int DecisionTape::made() const {
  std::lock_guard<std::mutex> lock(mu_);
  return made_;
}

std::string LineDecisionKey(const LineScene& s) {
  std::string key = CanonicalGrating(s.grating);
  key += '|';
  key += CanonicalSource(s.source);
  key += '|';
  key += CanonicalElements(s.elements);
  key += "|spectrum";
  for (double v : s.spectrum.wavelengths) key += ',' + CanonicalNumber(v);
  key += ";";
  for (double v : s.spectrum.weights) key += ',' + CanonicalNumber(v);
  for (double v : {s.distance, s.sensor.pitch, s.sensor.origin, s.tolerance, s.sampling_factor}) {
    key += '|';
    key += CanonicalNumber(v);
  }
  for (int v : {s.sensor.n, static_cast<int>(s.method), static_cast<int>(s.mapping),
                s.sum_is_output ? 1 : 0, static_cast<int>(s.paraxial_preference)}) {
    key += '|';
    key += std::to_string(v);
  }
  return key;
}

StatusOr<MethodChoice> ChooseLineMethodTaped(const LineScene& scene,
                                             const PreparedWdfStore* store, DecisionTape* tape) {
  if (tape == nullptr) return ChooseLineMethod(scene, store);
  return tape->Decide(LineDecisionKey(scene) + (store != nullptr ? "|store" : "|no store"), store,
                      [&](const PreparedWdfStore* asked) { return ChooseLineMethod(scene, asked); });
}

}  // namespace fringe
