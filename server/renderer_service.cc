#include "renderer_service.h"

#include "convert.h"

namespace fringe::server {
namespace {

Call CallOf(grpc::ServerContext* context) {
  Call call;
  call.transport = "grpc";
  const auto& md = context->client_metadata();
  if (auto it = md.find("x-request-id"); it != md.end()) {
    call.request_id.assign(it->second.data(), it->second.size());
  }
  if (auto it = md.find("authorization"); it != md.end()) {
    call.authorization.assign(it->second.data(), it->second.size());
  }
  call.client_gone = [context] { return context->IsCancelled(); };
  return call;
}

template <typename Message>
Sink<Message> SinkOf(grpc::ServerWriter<Message>* writer) {
  return [writer](const Message& m) { return writer->Write(m); };
}

}  // namespace

grpc::Status RendererService::Render(grpc::ServerContext* context, const v1::RenderRequest* request,
                                     grpc::ServerWriter<v1::RenderResponse>* writer) {
  Call call = CallOf(context);
  return ToGrpc(core_->Render(*request, call, SinkOf(writer)));
}

grpc::Status RendererService::RenderRays(grpc::ServerContext* context,
                                         const v1::RaysRequest* request,
                                         grpc::ServerWriter<v1::RaysResponse>* writer) {
  Call call = CallOf(context);
  return ToGrpc(core_->RenderRays(*request, call, SinkOf(writer)));
}

grpc::Status RendererService::RenderSweep(grpc::ServerContext* context,
                                          const v1::SweepRequest* request,
                                          grpc::ServerWriter<v1::SweepResponse>* writer) {
  Call call = CallOf(context);
  return ToGrpc(core_->RenderSweep(*request, call, SinkOf(writer)));
}

grpc::Status RendererService::Plan(grpc::ServerContext* context, const v1::PlanRequest* request,
                                   v1::RenderPlan* response) {
  Call call = CallOf(context);
  return ToGrpc(core_->Plan(*request, call, response));
}

grpc::Status RendererService::ComputeWdf(grpc::ServerContext* context,
                                         const v1::WdfRequest* request, v1::WdfResponse* response) {
  Call call = CallOf(context);
  return ToGrpc(core_->ComputeWdf(*request, call, response));
}

grpc::Status RendererService::GetCacheStats(grpc::ServerContext* context,
                                            const v1::CacheStatsRequest*,
                                            v1::CacheStats* response) {
  Call call = CallOf(context);
  return ToGrpc(core_->GetCacheStats(call, response));
}

grpc::Status RendererService::ClearCache(grpc::ServerContext* context,
                                         const v1::ClearCacheRequest* request,
                                         v1::CacheStats* response) {
  Call call = CallOf(context);
  return ToGrpc(core_->ClearCache(*request, call, response));
}

grpc::Status RendererService::GetServerInfo(grpc::ServerContext* context,
                                            const v1::CacheStatsRequest*,
                                            v1::ServerInfo* response) {
  Call call = CallOf(context);
  return ToGrpc(core_->GetServerInfo(call, response));
}

}  // namespace fringe::server
