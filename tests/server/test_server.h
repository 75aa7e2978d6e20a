// A real fringe.v1 server for tests: the service on an ephemeral loopback
// port (127.0.0.1:0), with health checking as fringe-server has it, stopped
// by the destructor. service() is the transport-free core behind it.
#pragma once

#include <grpcpp/grpcpp.h>
#include <grpcpp/health_check_service_interface.h>

#include <memory>
#include <string>

#include "fringe/v1/fringe.grpc.pb.h"
#include "renderer_service.h"

namespace fringe::testing {

class TestServer {
 public:
  explicit TestServer(server::ServiceConfig config = {}) {
    core_ = std::make_unique<server::ServiceCore>(std::move(config));
    service_ = std::make_unique<server::RendererService>(core_.get());
    grpc::EnableDefaultHealthCheckService(true);
    grpc::ServerBuilder builder;
    builder.AddListeningPort("127.0.0.1:0", grpc::InsecureServerCredentials(), &port_);
    builder.RegisterService(service_.get());
    builder.AddChannelArgument(GRPC_ARG_HTTP2_STREAM_LOOKAHEAD_BYTES, 8 << 20);
    builder.AddChannelArgument(GRPC_ARG_HTTP2_MAX_FRAME_SIZE, 1 << 20);
    server_ = builder.BuildAndStart();
    server_->GetHealthCheckService()->SetServingStatus("fringe.v1.Renderer", true);
  }
  ~TestServer() { server_->Shutdown(std::chrono::system_clock::now()); }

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
  int port_ = 0;
};

}  // namespace fringe::testing
