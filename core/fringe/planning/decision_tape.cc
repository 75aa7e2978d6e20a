#include "fringe/planning/decision_tape.h"

#include <utility>

#include "fringe/phase_space/wdf_store.h"

namespace fringe {

DecisionTape::DecisionTape(std::vector<TapedDecision> decisions)
    : replaying_(true), decisions_(std::move(decisions)), used_(decisions_.size(), false) {}

StatusOr<MethodChoice> DecisionTape::Decide(
    const std::string& key, const std::function<StatusOr<MethodChoice>()>& decide) {
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (replaying_) {
      for (std::size_t i = 0; i < decisions_.size(); ++i) {
        if (!used_[i] && decisions_[i].key == key) {
          used_[i] = true;
          ++taken_;
          return decisions_[i].choice;
        }
      }
    }
  }
  // (Decided outside the lock: a choice may take milliseconds.)
  StatusOr<MethodChoice> choice = decide();
  std::lock_guard<std::mutex> lock(mu_);
  ++made_;
  if (choice.ok() && !replaying_) decisions_.push_back({key, *choice});
  return choice;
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
  return tape->Decide(LineDecisionKey(scene), [&] { return ChooseLineMethod(scene, store); });
}

}  // namespace fringe
