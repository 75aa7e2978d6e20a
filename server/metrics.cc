#include "metrics.h"

#include <prometheus/text_serializer.h>

namespace fringe::server {
namespace {

// 1 ms to about 100 s, three buckets a decade.
prometheus::Histogram::BucketBoundaries RenderBuckets() {
  prometheus::Histogram::BucketBoundaries b;
  for (double decade = 1e-3; decade < 200; decade *= 10) {
    for (double m : {1.0, 2.0, 5.0}) b.push_back(decade * m);
  }
  return b;
}

}  // namespace

Metrics::Metrics()
    : registry_(std::make_shared<prometheus::Registry>()),
      requests_(prometheus::BuildCounter()
                    .Name("fringe_requests_total")
                    .Help("Requests by RPC and transport")
                    .Register(*registry_)),
      errors_(prometheus::BuildCounter()
                  .Name("fringe_request_errors_total")
                  .Help("Failed requests by RPC and status code")
                  .Register(*registry_)),
      render_seconds_(prometheus::BuildHistogram()
                          .Name("fringe_render_seconds")
                          .Help("Render compute time by the method used")
                          .Register(*registry_)),
      in_flight_(prometheus::BuildGauge()
                     .Name("fringe_renders_in_flight")
                     .Help("Renders holding a slot now")
                     .Register(*registry_)),
      cache_hits_(prometheus::BuildCounter()
                      .Name("fringe_cache_hits_total")
                      .Help("WDF cache hits by tier")
                      .Register(*registry_)),
      cache_misses_(prometheus::BuildCounter()
                        .Name("fringe_cache_misses_total")
                        .Help("WDF cache misses by tier")
                        .Register(*registry_)),
      cache_bytes_(prometheus::BuildGauge()
                       .Name("fringe_cache_bytes")
                       .Help("WDF cache bytes held by tier")
                       .Register(*registry_)),
      cache_entries_(prometheus::BuildGauge()
                         .Name("fringe_cache_entries")
                         .Help("WDF cache entries by tier")
                         .Register(*registry_)),
      cache_available_(prometheus::BuildGauge()
                           .Name("fringe_cache_available")
                           .Help("1 when the WDF cache tier is reachable")
                           .Register(*registry_)),
      cache_errors_(prometheus::BuildCounter()
                        .Name("fringe_cache_errors_total")
                        .Help("Failed WDF cache tier commands (redis)")
                        .Register(*registry_)) {
  in_flight_.Add({});
}

void Metrics::CountRequest(const std::string& rpc, const std::string& transport, StatusCode code) {
  requests_.Add({{"rpc", rpc}, {"transport", transport}}).Increment();
  if (code != StatusCode::kOk)
    errors_.Add({{"rpc", rpc}, {"code", StatusCodeName(code)}}).Increment();
}

void Metrics::ObserveRender(Method method, double seconds) {
  render_seconds_.Add({{"method", MethodName(method)}}, RenderBuckets()).Observe(seconds);
}

std::string Metrics::Text(const CacheStatsSnapshot& cache, int in_flight) {
  {
    std::lock_guard lock(mu_);
    in_flight_.Add({}).Set(in_flight);
    for (const TierStats& t : cache.tiers) {
      const auto advance = [&](prometheus::Family<prometheus::Counter>& family,
                               std::map<std::string, std::int64_t>& last, std::int64_t now) {
        prometheus::Counter& c = family.Add({{"tier", t.name}});
        const std::int64_t before = last[t.name];
        if (now > before) c.Increment(static_cast<double>(now - before));
        last[t.name] = std::max(before, now);
      };
      advance(cache_hits_, last_hits_, t.hits);
      advance(cache_misses_, last_misses_, t.misses);
      cache_bytes_.Add({{"tier", t.name}}).Set(static_cast<double>(t.bytes));
      cache_entries_.Add({{"tier", t.name}}).Set(static_cast<double>(t.entries));
      cache_available_.Add({{"tier", t.name}}).Set(t.available ? 1 : 0);
      advance(cache_errors_, last_errors_, t.errors);
    }
  }
  return prometheus::TextSerializer().Serialize(registry_->Collect());
}

}  // namespace fringe::server
