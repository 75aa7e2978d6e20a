// Shared pieces of the benchmark binaries: repeated runs reported by their
// median (this 2-core machine drifts by 15 % between runs), and a reporter
// that keeps each benchmark's time for the ratio tables.
#pragma once

#include <benchmark/benchmark.h>

#include <cstring>
#include <map>
#include <string>
#include <vector>

#include "fringe/base/scratch_pool.h"

namespace fringe::bench {

// The server's memory policy (fringe::ConfigureRenderMemory), so that a
// bench times what a server does: under glibc's defaults a repeated render
// faults its pages in afresh on some runs and not on others (a 1D render
// measured 2.7 or 8.5 ms by the heap's history).
inline void UseServerMemory() { ConfigureRenderMemory(); }

// argv plus --benchmark_repetitions=5 and aggregates-only reporting, unless
// the caller set repetitions. The strings live as long as the returned vector.
inline std::vector<char*> WithRepetitions(int argc, char** argv) {
  static std::string reps = "--benchmark_repetitions=5",
                     only = "--benchmark_report_aggregates_only=true";
  std::vector<char*> out(argv, argv + argc);
  bool given = false;
  for (int i = 1; i < argc; ++i)
    given = given || std::strncmp(argv[i], "--benchmark_repetitions", 23) == 0;
  if (!given) {
    out.push_back(reps.data());
    out.push_back(only.data());
  }
  return out;
}

// Prints the usual table and keeps, per run name (e.g. "Fresnel/1024/real_time"),
// the median over repetitions (or the single run's time) in the display unit.
class MedianReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    ConsoleReporter::ReportRuns(runs);
    for (const Run& r : runs) {
      if (r.error_occurred) continue;
      const bool median = r.run_type == Run::RT_Aggregate && r.aggregate_name == "median";
      if (median || (r.run_type == Run::RT_Iteration && r.repetitions <= 1)) {
        times_[r.run_name.str()] = r.GetAdjustedRealTime();
      }
    }
  }
  // The time of the first run whose name starts with prefix (0 if none).
  double Time(const std::string& prefix) const {
    for (const auto& [name, t] : times_) {
      if (name.rfind(prefix, 0) == 0) return t;
    }
    return 0;
  }

 private:
  std::map<std::string, double> times_;
};

}  // namespace fringe::bench
