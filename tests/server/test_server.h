// A real fringe.v1 server for tests: the service on an ephemeral loopback
// port (127.0.0.1:0), with health checking as fringe-server has it, stopped
// by the destructor. service() is the transport-free core behind it.
#pragma once

#include <grpcpp/grpcpp.h>
#include <grpcpp/health_check_service_interface.h>

#include <chrono>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "fringe/v1/fringe.grpc.pb.h"
#include "http_gateway.h"
#include "renderer_service.h"

namespace fringe::testing {

class TestServer {
 public:
  explicit TestServer(server::ServiceConfig config = {},
                      std::shared_ptr<grpc::ServerCredentials> credentials =
                          grpc::InsecureServerCredentials()) {
    core_ = std::make_unique<server::ServiceCore>(std::move(config));
    service_ = std::make_unique<server::RendererService>(core_.get());
    grpc::EnableDefaultHealthCheckService(true);
    grpc::ServerBuilder builder;
    builder.AddListeningPort("127.0.0.1:0", credentials, &port_);
    builder.RegisterService(service_.get());
    builder.AddChannelArgument(GRPC_ARG_HTTP2_STREAM_LOOKAHEAD_BYTES, 8 << 20);
    builder.AddChannelArgument(GRPC_ARG_HTTP2_MAX_FRAME_SIZE, 1 << 20);
    server_ = builder.BuildAndStart();
    server_->GetHealthCheckService()->SetServingStatus("fringe.v1.Renderer", true);
  }
  ~TestServer() {
    if (http_) http_->Stop();
    server_->Shutdown(std::chrono::system_clock::now());
  }

  // Also serves the HTTP gateway over the same core on an ephemeral
  // loopback port; returns it (0 if it could not bind).
  int StartHttp(server::HttpConfig config = {}) {
    config.listen = "127.0.0.1:0";
    http_ = std::make_unique<server::HttpGateway>(core_.get(), std::move(config));
    const StatusOr<int> port = http_->Start();
    return port.ok() ? *port : 0;
  }

  std::string address() const { return "127.0.0.1:" + std::to_string(port_); }
  int port() const { return port_; }
  server::ServiceCore& service() { return *core_; }
  std::shared_ptr<grpc::Channel> Channel() const {
    grpc::ChannelArguments args;
    args.SetInt(GRPC_ARG_HTTP2_STREAM_LOOKAHEAD_BYTES, 8 << 20);
    args.SetInt(GRPC_ARG_HTTP2_MAX_FRAME_SIZE, 1 << 20);
    return grpc::CreateCustomChannel(address(), grpc::InsecureChannelCredentials(), args);
  }
  std::unique_ptr<v1::Renderer::Stub> Stub() const { return v1::Renderer::NewStub(Channel()); }

 private:
  std::unique_ptr<server::ServiceCore> core_;
  std::unique_ptr<server::RendererService> service_;
  std::unique_ptr<grpc::Server> server_;
  std::unique_ptr<server::HttpGateway> http_;
  int port_ = 0;
};

// A whole Render stream read through a stub: progress, the result and the
// float image put together from its chunks.
struct Rendered {
  grpc::Status status;
  std::vector<v1::Progress> progress;
  v1::RenderResult result;
  std::vector<float> pixels;
  int chunks = 0;
};

inline Rendered Render(v1::Renderer::Stub& stub, const v1::Scene& scene, double timeout_s = 120) {
  grpc::ClientContext ctx;
  ctx.set_deadline(std::chrono::system_clock::now() +
                   std::chrono::milliseconds(static_cast<long long>(timeout_s * 1000)));
  // The server has just started: a channel that meets a transient connect
  // failure on a loaded machine waits for it (up to the deadline) instead
  // of failing the call UNAVAILABLE before it reaches the server.
  ctx.set_wait_for_ready(true);
  v1::RenderRequest request;
  *request.mutable_scene() = scene;
  auto reader = stub.Render(&ctx, request);
  Rendered out;
  v1::RenderResponse r;
  while (reader->Read(&r)) {
    if (r.has_progress()) out.progress.push_back(r.progress());
    if (r.has_result()) {
      out.result = r.result();
      out.pixels.assign(static_cast<std::size_t>(r.result().info().float_count()), 0.f);
    }
    if (r.has_chunk()) {
      ++out.chunks;
      std::memcpy(out.pixels.data() + r.chunk().offset(), r.chunk().data().data(),
                  r.chunk().data().size());
    }
  }
  out.status = reader->Finish();
  return out;
}

}  // namespace fringe::testing
