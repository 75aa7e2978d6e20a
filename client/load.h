// `fringe bench`: a load generator. N client threads render a mix of scenes
// through one channel (replicas, TLS and tokens as for every command) for a
// bounded time, and report throughput, latency percentiles and outcomes by
// status code. Overload answers (RESOURCE_EXHAUSTED, UNAVAILABLE) are
// expected and counted; any other error fails the run.
#pragma once

#include <grpcpp/grpcpp.h>

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "fringe/v1/fringe.grpc.pb.h"

namespace fringe::client {

struct LoadConfig {
  int clients = 8;
  double seconds = 10;
  double call_timeout_s = 120;
  std::vector<v1::Scene> scenes;  // taken in turn by each client
};

struct LoadReport {
  long long calls = 0;
  std::map<std::string, long long> outcomes;              // "OK", "RESOURCE_EXHAUSTED", ...
  double seconds = 0;                                     // wall time of the run
  double p50_ms = 0, p90_ms = 0, p99_ms = 0, max_ms = 0;  // completed renders (OK)
  long long floats = 0;                                   // image floats received
  long long unexpected() const;                           // calls that ended in any other error
  std::string ToJson() const;
};

// `prepare` adds the deadline-independent per-call settings (the token).
LoadReport RunLoad(const LoadConfig& config, const std::shared_ptr<grpc::Channel>& channel,
                   const std::function<void(grpc::ClientContext*)>& prepare);

}  // namespace fringe::client
