// The fringe.v1.Renderer gRPC service: a thin adapter that turns each call's
// ServerContext and writer into a Call and a Sink for ServiceCore (which does
// the work, shared with the HTTP gateway), and its Status into grpc::Status.
#pragma once

#include <memory>

#include "fringe/v1/fringe.grpc.pb.h"
#include "service_core.h"

namespace fringe::server {

class RendererService final : public v1::Renderer::Service {
 public:
  explicit RendererService(ServiceCore* core) : core_(core) {}

  grpc::Status Render(grpc::ServerContext* context, const v1::RenderRequest* request,
                      grpc::ServerWriter<v1::RenderResponse>* writer) override;
  grpc::Status RenderRays(grpc::ServerContext* context, const v1::RaysRequest* request,
                          grpc::ServerWriter<v1::RaysResponse>* writer) override;
  grpc::Status RenderSweep(grpc::ServerContext* context, const v1::SweepRequest* request,
                           grpc::ServerWriter<v1::SweepResponse>* writer) override;
  grpc::Status Plan(grpc::ServerContext* context, const v1::PlanRequest* request,
                    v1::RenderPlan* response) override;
  grpc::Status ComputeWdf(grpc::ServerContext* context, const v1::WdfRequest* request,
                          v1::WdfResponse* response) override;
  grpc::Status GetCacheStats(grpc::ServerContext* context, const v1::CacheStatsRequest* request,
                             v1::CacheStats* response) override;
  grpc::Status ClearCache(grpc::ServerContext* context, const v1::ClearCacheRequest* request,
                          v1::CacheStats* response) override;
  grpc::Status GetServerInfo(grpc::ServerContext* context, const v1::CacheStatsRequest* request,
                             v1::ServerInfo* response) override;

 private:
  ServiceCore* core_;
};

}  // namespace fringe::server
