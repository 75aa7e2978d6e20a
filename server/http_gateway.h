// The HTTP/JSON way in for browsers and web dashboards, served by
// fringe-server itself on a second port (--http-listen), over the same
// ServiceCore as the gRPC service (no loop back through gRPC):
//
//   POST /fringe.v1.Renderer/<Method>
//     application/json           Connect unary: the request message as
//                                protobuf JSON in, the reply message out.
//                                Render's reply is a RenderReply (result,
//                                PNG on request, float data unless omitted).
//     application/connect+json   Connect server streaming (Render,
//                                RenderRays): enveloped messages out
//                                (progress, result, chunks), then the
//                                end-of-stream message carrying any error.
//     Errors are Connect errors, {"code": "invalid_argument", "message":
//     ...}, with gRPC's message and the Connect HTTP status (400, 429, ...).
//   GET /healthz                 {"status": "SERVING"} (503 NOT_SERVING once draining)
//   GET /metrics                 Prometheus text (metrics.h)
//
// With tokens (ServiceConfig.tokens) the API and /metrics need
// "Authorization: Bearer <token>" (else 401 unauthenticated); /healthz, the
// dashboard's files and /examples stay open. With tls_cert/tls_key: HTTPS.
//   GET /                        the dashboard (server/web/), GET /examples the example scenes
//
// CORS: requests whose Origin is in cors_origins ("*": any) get
// Access-Control-Allow-Origin, and preflight OPTIONS is answered.
#pragma once

#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "fringe/base/status.h"
#include "service_core.h"

namespace httplib {
class Server;
}

namespace fringe::server {

struct HttpConfig {
  std::string listen = "127.0.0.1:0";  // host:port (port 0: any free one)
  std::vector<std::string> cors_origins;
  int threads = 8;
  std::size_t max_body_bytes = 64u << 20;
  std::string tls_cert, tls_key;  // PEM files: HTTPS when set
};

// The Connect protocol's name of a code ("invalid_argument", "canceled"...)
// and the HTTP status Connect gives it (400, 499, ...).
const char* ConnectCodeName(StatusCode code);
int ConnectHttpStatus(StatusCode code);

// A Connect envelope: one flags byte (0x02: end of stream), the payload's
// length big-endian in four bytes, the payload.
std::string ConnectEnvelope(unsigned char flags, const std::string& payload);

class HttpGateway {
 public:
  HttpGateway(ServiceCore* core, HttpConfig config);
  ~HttpGateway();

  // Binds and serves on a thread of its own; returns the bound port.
  // Errors: INVALID_ARGUMENT for a malformed address (ParseListenAddress),
  // UNAVAILABLE with the reason when it cannot bind (a port in use).
  StatusOr<int> Start();
  void Stop();

 private:
  void Routes();

  ServiceCore* core_;
  HttpConfig config_;
  std::unique_ptr<httplib::Server> server_;
  std::thread thread_;
};

}  // namespace fringe::server
