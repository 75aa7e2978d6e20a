// The fringe.v1.Renderer methods without a transport: each takes the request
// message, a Call (request id, how to tell that the client has gone) and a
// sink for streamed replies, runs the core under the server's limits and
// cache, records metrics, and logs the request. The gRPC service
// (renderer_service.h) and the HTTP/JSON gateway (http_gateway.h) are thin
// adapters over one ServiceCore, so both serve the same cache, limits and
// counters with one conversion (convert.h).
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <string>

#include "auth.h"
#include "fringe/base/status.h"
#include "fringe/render/render.h"
#include "fringe/render/sweep.h"
#include "fringe/v1/fringe.pb.h"
#include "metrics.h"
#include "wdf_cache.h"

namespace fringe::server {

struct ServiceConfig {
  RenderLimits limits;
  int max_concurrent_renders = 4;  // over it: RESOURCE_EXHAUSTED
  long long max_rays = 16LL << 20;
  int max_sweep_planes = kMaxSweepPlanes;
  int threads = 0;  // per render; <= 0: all cores
  CacheConfig cache;
  TokenSet tokens;  // empty: no authentication
  // How the transports are set up (main sets them; GetServerInfo reports them).
  bool tls = false;
  bool http = false;
  int max_message_bytes = 4 << 20;  // gRPC's largest request (gRPC's default)
};

// One request as the core sees it, whichever transport carried it.
struct Call {
  std::string transport = "grpc";     // "grpc" or "http": a metrics label
  std::string request_id;             // the client's x-request-id; empty: one is assigned
  std::string authorization;          // the client's "Bearer <token>", if any
  std::function<bool()> client_gone;  // polled while working; empty: never
};

// Writes one streamed reply; false when the client has gone.
template <typename Message>
using Sink = std::function<bool(const Message&)>;

class ServiceCore {
 public:
  explicit ServiceCore(ServiceConfig config);

  Status Render(const v1::RenderRequest& request, Call& call, const Sink<v1::RenderResponse>& out);
  // The render's plan without rendering (PlanScene): no render slot, no cache writes.
  Status Plan(const v1::PlanRequest& request, Call& call, v1::RenderPlan* response);
  Status RenderRays(const v1::RaysRequest& request, Call& call, const Sink<v1::RaysResponse>& out);
  // A sweep (sweep.h): one render slot for all its planes, each streamed
  // (header, then float chunks) as it is made.
  Status RenderSweep(const v1::SweepRequest& request, Call& call,
                     const Sink<v1::SweepResponse>& out);
  Status ComputeWdf(const v1::WdfRequest& request, Call& call, v1::WdfResponse* response);
  Status GetCacheStats(Call& call, v1::CacheStats* response);
  Status ClearCache(const v1::ClearCacheRequest& request, Call& call, v1::CacheStats* response);
  Status GetServerInfo(Call& call, v1::ServerInfo* response);

  int in_flight() const { return in_flight_.load(); }
  WdfCache& cache() { return cache_; }
  Metrics& metrics() { return metrics_; }
  // Prometheus text: the counters plus the cache and in-flight gauges now.
  std::string MetricsText();
  // False once the server drains (health says NOT_SERVING).
  bool serving() const { return serving_.load(); }
  void set_serving(bool serving) { serving_ = serving; }
  const ServiceConfig& config() const { return config_; }

 private:
  class Admission;  // holds one of max_concurrent_renders slots
  // The core's options for one request: the server's threads, limits and
  // cache, and the request's cancel flag.
  RenderOptions OptionsFor(const std::atomic<bool>* cancel);
  // Assigns the request id and checks the token: UNAUTHENTICATED (counted
  // and logged) when the server has tokens and the call none it accepts.
  Status Admit(const char* rpc, Call& call);
  // Counts (when failed, or `count_ok`) and logs a failure; returns `status`.
  Status Finish(const char* rpc, const Call& call, double seconds, const Status& status,
                bool count_ok = true);

  ServiceConfig config_;
  WdfCache cache_;
  Metrics metrics_;
  std::atomic<int> in_flight_{0};
  std::atomic<std::uint64_t> requests_{0};
  std::atomic<bool> serving_{true};
};

}  // namespace fringe::server
