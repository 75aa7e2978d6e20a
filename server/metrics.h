// The server's Prometheus metrics (prometheus-cpp's registry and text
// serializer; served by the HTTP gateway at GET /metrics):
//   fringe_requests_total{rpc,transport}       every request
//   fringe_request_errors_total{rpc,code}      those that failed, by status code
//   fringe_render_seconds{method}              render time histogram by the method used
//   fringe_renders_in_flight                   renders holding a slot now
//   fringe_cache_hits_total{tier}, fringe_cache_misses_total{tier},
//   fringe_cache_bytes{tier}, fringe_cache_entries{tier}   the WDF cache's tiers
//   fringe_cache_available{tier}, fringe_cache_errors_total{tier}   1 when reachable;
//                                              failed commands (the redis tier)
#pragma once

#include <prometheus/counter.h>
#include <prometheus/family.h>
#include <prometheus/gauge.h>
#include <prometheus/histogram.h>
#include <prometheus/registry.h>

#include <map>
#include <memory>
#include <mutex>
#include <string>

#include "fringe/base/status.h"
#include "fringe/wave/propagation.h"
#include "wdf_cache.h"

namespace fringe::server {

class Metrics {
 public:
  Metrics();

  void CountRequest(const std::string& rpc, const std::string& transport, StatusCode code);
  void ObserveRender(Method method, double seconds);

  // The text exposition format, with the cache's tiers and the renders in
  // flight read now.
  std::string Text(const CacheStatsSnapshot& cache, int in_flight);

 private:
  std::shared_ptr<prometheus::Registry> registry_;
  prometheus::Family<prometheus::Counter>& requests_;
  prometheus::Family<prometheus::Counter>& errors_;
  prometheus::Family<prometheus::Histogram>& render_seconds_;
  prometheus::Family<prometheus::Gauge>& in_flight_;
  prometheus::Family<prometheus::Counter>& cache_hits_;
  prometheus::Family<prometheus::Counter>& cache_misses_;
  prometheus::Family<prometheus::Gauge>& cache_bytes_;
  prometheus::Family<prometheus::Gauge>& cache_entries_;
  prometheus::Family<prometheus::Gauge>& cache_available_;
  prometheus::Family<prometheus::Counter>& cache_errors_;
  std::mutex mu_;  // the cache counters' last values (they advance by the difference)
  std::map<std::string, std::int64_t> last_hits_, last_misses_, last_errors_;
};

}  // namespace fringe::server
