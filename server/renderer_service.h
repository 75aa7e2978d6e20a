// The fringe.v1.Renderer service: thin methods that convert the request
// (convert.h), run the core under the server's limits, stream the result,
// and log each request with its id, the method chosen and timings.
#pragma once

#include <atomic>
#include <cstdint>
#include <string>

#include "fringe/render.h"
#include "fringe/v1/fringe.grpc.pb.h"
#include "wdf_cache.h"

namespace fringe::server {

struct ServiceConfig {
  RenderLimits limits;
  int max_concurrent_renders = 4;  // over it: RESOURCE_EXHAUSTED
  long long max_rays = 16LL << 20;
  int threads = 0;  // per render; <= 0: all cores
  CacheConfig cache;
};

class RendererService final : public v1::Renderer::Service {
 public:
  explicit RendererService(ServiceConfig config);

  grpc::Status Render(grpc::ServerContext* context, const v1::RenderRequest* request,
                      grpc::ServerWriter<v1::RenderResponse>* writer) override;
  grpc::Status RenderRays(grpc::ServerContext* context, const v1::RaysRequest* request,
                          grpc::ServerWriter<v1::RaysResponse>* writer) override;
  grpc::Status ComputeWdf(grpc::ServerContext* context, const v1::WdfRequest* request,
                          v1::WdfResponse* response) override;
  grpc::Status GetCacheStats(grpc::ServerContext* context, const v1::CacheStatsRequest* request,
                             v1::CacheStats* response) override;
  grpc::Status ClearCache(grpc::ServerContext* context, const v1::ClearCacheRequest* request,
                          v1::CacheStats* response) override;
  grpc::Status GetServerInfo(grpc::ServerContext* context, const v1::CacheStatsRequest* request,
                             v1::ServerInfo* response) override;

  int in_flight() const { return in_flight_.load(); }
  WdfCache& cache() { return cache_; }

 private:
  class Admission;  // holds one of max_concurrent_renders slots
  std::string NextRequestId(grpc::ServerContext* context);

  ServiceConfig config_;
  WdfCache cache_;
  std::atomic<int> in_flight_{0};
  std::atomic<std::uint64_t> requests_{0};
};

}  // namespace fringe::server
