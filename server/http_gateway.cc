#include "http_gateway.h"

#include <httplib.h>
#include <spdlog/spdlog.h>
#include <sys/socket.h>

#include <algorithm>
#include <chrono>
#include <functional>
#include <map>
#include <optional>

#include "json.h"
#include "listen_address.h"
#include "peer_socket.h"
#include "web_assets.h"

namespace fringe::server {
namespace {

constexpr const char* kJson = "application/json";
constexpr const char* kConnectJson = "application/connect+json";
constexpr unsigned char kEndStream = 0x02;
constexpr unsigned char kCompressed = 0x01;

using AnySink = std::function<bool(const google::protobuf::Message&)>;

// {"code": "invalid_argument", "message": "..."}, printed (and escaped) by
// protobuf's JSON printer.
std::string ErrorJson(const Status& status) {
  v1::ConnectError error;
  error.set_code(ConnectCodeName(status.code()));
  error.set_message(status.message());
  return v1::ToJson(error);
}

}  // namespace

std::string ConnectEnvelope(unsigned char flags, const std::string& payload) {
  std::string out(5, '\0');
  out[0] = static_cast<char>(flags);
  const auto n = static_cast<std::uint32_t>(payload.size());
  for (int i = 0; i < 4; ++i) out[1 + i] = static_cast<char>((n >> (8 * (3 - i))) & 0xff);
  return out + payload;
}

namespace {

// The one message of a streaming request body.
StatusOr<std::string> Unenvelope(const std::string& body) {
  if (body.size() < 5) {
    return InvalidArgumentError("a Connect streaming request needs an enveloped message");
  }
  if (static_cast<unsigned char>(body[0]) & kCompressed) {
    return UnimplementedError("compressed Connect messages are not supported");
  }
  std::uint32_t n = 0;
  for (int i = 0; i < 4; ++i) n = (n << 8) | static_cast<unsigned char>(body[1 + i]);
  if (body.size() != 5 + static_cast<std::size_t>(n)) {
    return InvalidArgumentError("the Connect envelope says " + std::to_string(n) +
                                " bytes, the body holds " + std::to_string(body.size() - 5));
  }
  return body.substr(5);
}

template <typename Message>
StatusOr<Message> Parse(const std::string& json, const char* rpc) {
  Message m;
  if (const std::string e = v1::ParseJson(json.empty() ? "{}" : json, &m); !e.empty()) {
    return InvalidArgumentError(std::string(rpc) + " request: " + e);
  }
  return m;
}

using UnaryForm = std::function<Status(const std::string& json, Call& call, std::string* reply)>;

// A unary method's JSON form: parse the request, call, print the reply.
template <typename Request, typename Reply>
UnaryForm Unary(const char* rpc, std::function<Status(const Request&, Call&, Reply*)> method) {
  return [rpc, method](const std::string& json, Call& call, std::string* reply) -> Status {
    FRINGE_ASSIGN_OR_RETURN(Request req, Parse<Request>(json, rpc));
    Reply r;
    FRINGE_RETURN_IF_ERROR(method(req, call, &r));
    *reply = v1::ToJson(r, true);
    return OkStatus();
  };
}

// Each method's unary form (JSON in, JSON out) and, for the streaming ones,
// its streaming form (JSON in, messages to a sink).
struct Procedure {
  UnaryForm unary;
  std::function<Status(const std::string& json, Call& call, const AnySink& out)> stream;
};

std::map<std::string, Procedure> Procedures(ServiceCore* core) {
  std::map<std::string, Procedure> p;
  p["Render"] = {
      [core](const std::string& json, Call& call, std::string* reply) -> Status {
        FRINGE_ASSIGN_OR_RETURN(v1::RenderRequest req, Parse<v1::RenderRequest>(json, "Render"));
        v1::RenderReply r;
        const Status s = core->Render(req, call, [&r](const v1::RenderResponse& m) {
          if (m.has_result()) *r.mutable_result() = m.result();
          if (m.has_chunk()) r.mutable_data()->append(m.chunk().data());
          if (m.has_file()) r.mutable_file()->append(m.file().data());
          return true;
        });
        if (s.ok()) *reply = v1::ToJson(r, true);
        return s;
      },
      [core](const std::string& json, Call& call, const AnySink& out) -> Status {
        FRINGE_ASSIGN_OR_RETURN(v1::RenderRequest req, Parse<v1::RenderRequest>(json, "Render"));
        return core->Render(req, call, [&out](const v1::RenderResponse& m) { return out(m); });
      }};
  p["RenderRays"] = {
      nullptr, [core](const std::string& json, Call& call, const AnySink& out) -> Status {
        FRINGE_ASSIGN_OR_RETURN(v1::RaysRequest req, Parse<v1::RaysRequest>(json, "RenderRays"));
        return core->RenderRays(req, call, [&out](const v1::RaysResponse& m) { return out(m); });
      }};
  p["RenderSweep"] = {
      nullptr, [core](const std::string& json, Call& call, const AnySink& out) -> Status {
        FRINGE_ASSIGN_OR_RETURN(v1::SweepRequest req, Parse<v1::SweepRequest>(json, "RenderSweep"));
        return core->RenderSweep(req, call, [&out](const v1::SweepResponse& m) { return out(m); });
      }};
  p["Plan"] = {Unary<v1::PlanRequest, v1::RenderPlan>(
                   "Plan", [core](const v1::PlanRequest& req, Call& call,
                                  v1::RenderPlan* r) { return core->Plan(req, call, r); }),
               nullptr};
  p["ComputeWdf"] = {
      Unary<v1::WdfRequest, v1::WdfResponse>(
          "ComputeWdf", [core](const v1::WdfRequest& req, Call& call,
                               v1::WdfResponse* r) { return core->ComputeWdf(req, call, r); }),
      nullptr};
  p["GetCacheStats"] = {
      Unary<v1::CacheStatsRequest, v1::CacheStats>(
          "GetCacheStats", [core](const v1::CacheStatsRequest&, Call& call,
                                  v1::CacheStats* r) { return core->GetCacheStats(call, r); }),
      nullptr};
  p["ClearCache"] = {
      Unary<v1::ClearCacheRequest, v1::CacheStats>(
          "ClearCache", [core](const v1::ClearCacheRequest& req, Call& call,
                               v1::CacheStats* r) { return core->ClearCache(req, call, r); }),
      nullptr};
  p["GetServerInfo"] = {
      Unary<v1::CacheStatsRequest, v1::ServerInfo>(
          "GetServerInfo", [core](const v1::CacheStatsRequest&, Call& call,
                                  v1::ServerInfo* r) { return core->GetServerInfo(call, r); }),
      nullptr};
  return p;
}

// The content type without parameters ("application/json; charset=utf-8").
std::string MediaType(const httplib::Request& req) {
  std::string t = req.get_header_value("Content-Type");
  t = t.substr(0, t.find(';'));
  t.erase(std::remove(t.begin(), t.end(), ' '), t.end());
  std::transform(t.begin(), t.end(), t.begin(), [](unsigned char c) { return std::tolower(c); });
  return t;
}

// Connect-Timeout-Ms: the call is given up (the core cancelled) once it
// passes, and answers DEADLINE_EXCEEDED, as gRPC does.
struct Deadline {
  std::optional<std::chrono::steady_clock::time_point> at;
  long long ms = 0;
  bool passed() const { return at && std::chrono::steady_clock::now() >= *at; }
  Status Judge(Status st) const {
    if (st.code() == StatusCode::kCancelled && passed()) {
      return Status(StatusCode::kDeadlineExceeded,
                    "deadline exceeded: Connect-Timeout-Ms " + std::to_string(ms));
    }
    return st;
  }
};

StatusOr<Deadline> DeadlineOf(const httplib::Request& req, Call* call) {
  Deadline d;
  const std::string v = req.get_header_value("Connect-Timeout-Ms");
  if (v.empty()) return d;
  if (v.size() > 10 ||
      !std::all_of(v.begin(), v.end(), [](char c) { return c >= '0' && c <= '9'; })) {
    return InvalidArgumentError("Connect-Timeout-Ms must be 1 to 10 digits, got '" + v + "'");
  }
  d.ms = std::stoll(v);
  d.at = std::chrono::steady_clock::now() + std::chrono::milliseconds(d.ms);
  call->client_gone = [d] { return d.passed(); };
  return d;
}

void SendError(httplib::Response& res, const Status& status) {
  res.status = ConnectHttpStatus(status.code());
  res.set_content(ErrorJson(status), kJson);
}

}  // namespace

const char* ConnectCodeName(StatusCode code) {
  switch (code) {
    case StatusCode::kOk:
      return "ok";
    case StatusCode::kCancelled:
      return "canceled";
    case StatusCode::kUnknown:
      return "unknown";
    case StatusCode::kInvalidArgument:
      return "invalid_argument";
    case StatusCode::kDeadlineExceeded:
      return "deadline_exceeded";
    case StatusCode::kNotFound:
      return "not_found";
    case StatusCode::kAlreadyExists:
      return "already_exists";
    case StatusCode::kPermissionDenied:
      return "permission_denied";
    case StatusCode::kResourceExhausted:
      return "resource_exhausted";
    case StatusCode::kFailedPrecondition:
      return "failed_precondition";
    case StatusCode::kAborted:
      return "aborted";
    case StatusCode::kOutOfRange:
      return "out_of_range";
    case StatusCode::kUnimplemented:
      return "unimplemented";
    case StatusCode::kInternal:
      return "internal";
    case StatusCode::kUnavailable:
      return "unavailable";
    case StatusCode::kDataLoss:
      return "data_loss";
    case StatusCode::kUnauthenticated:
      return "unauthenticated";
  }
  return "unknown";
}

int ConnectHttpStatus(StatusCode code) {
  switch (code) {
    case StatusCode::kOk:
      return 200;
    case StatusCode::kCancelled:
      return 499;
    case StatusCode::kInvalidArgument:
    case StatusCode::kFailedPrecondition:
    case StatusCode::kOutOfRange:
      return 400;
    case StatusCode::kDeadlineExceeded:
      return 504;
    case StatusCode::kNotFound:
      return 404;
    case StatusCode::kAlreadyExists:
    case StatusCode::kAborted:
      return 409;
    case StatusCode::kPermissionDenied:
      return 403;
    case StatusCode::kResourceExhausted:
      return 429;
    case StatusCode::kUnimplemented:
      return 501;
    case StatusCode::kUnavailable:
      return 503;
    case StatusCode::kUnauthenticated:
      return 401;
    default:
      return 500;
  }
}

HttpGateway::HttpGateway(ServiceCore* core, HttpConfig config)
    : core_(core), config_(std::move(config)) {
  if (config_.tls_cert.empty()) {
    server_ = std::make_unique<httplib::Server>();
  } else {
    server_ =
        std::make_unique<httplib::SSLServer>(config_.tls_cert.c_str(), config_.tls_key.c_str());
  }
}

HttpGateway::~HttpGateway() { Stop(); }

void HttpGateway::Stop() {
  if (server_) server_->stop();
  if (thread_.joinable()) thread_.join();
}

StatusOr<int> HttpGateway::Start() {
  FRINGE_ASSIGN_OR_RETURN(const ListenAddress address,
                          ParseListenAddress("--http-listen", config_.listen, false));
  if (!server_->is_valid()) {
    return InvalidArgumentError("HTTPS cannot start with --tls-cert " + config_.tls_cert +
                                " and --tls-key " + config_.tls_key +
                                ": unreadable, or not a matching PEM certificate and key");
  }
  const int threads = std::max(1, config_.threads);
  server_->new_task_queue = [threads] { return new httplib::ThreadPool(threads); };
  server_->set_payload_max_length(config_.max_body_bytes);
  // httplib's default also sets SO_REUSEPORT, which lets a second server
  // bind the same port and take half of the requests: SO_REUSEADDR only
  // (a restart may still bind over connections in TIME_WAIT).
  server_->set_socket_options([](socket_t sock) {
    const int yes = 1;
    setsockopt(sock, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
  });
  Routes();
  const int bound = address.port == 0
                        ? server_->bind_to_any_port(address.host)
                        : (server_->bind_to_port(address.host, address.port) ? address.port : -1);
  if (bound <= 0) return ExplainBindFailure("--http-listen", address);
  thread_ = std::thread([this] { server_->listen_after_bind(); });
  // httplib's stop() does nothing until the listening loop runs: a Stop()
  // right after Start() would leave that thread serving forever.
  for (int i = 0; i < 5000 && !server_->is_running(); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return bound;
}

void HttpGateway::Routes() {
  httplib::Server& s = *server_;
  const std::vector<std::string> origins = config_.cors_origins;
  // CORS on every response to an allowed origin; preflight answered here.
  s.set_pre_routing_handler([origins](const httplib::Request& req, httplib::Response& res) {
    const std::string origin = req.get_header_value("Origin");
    const bool allowed = !origin.empty() &&
                         std::any_of(origins.begin(), origins.end(),
                                     [&](const std::string& o) { return o == "*" || o == origin; });
    if (allowed) {
      res.set_header("Access-Control-Allow-Origin", origin);
      res.set_header("Vary", "Origin");
      res.set_header("Access-Control-Expose-Headers", "Grpc-Status, Grpc-Message, X-Request-Id");
    }
    if (req.method == "OPTIONS") {
      if (allowed) {
        res.set_header("Access-Control-Allow-Methods", "GET, POST, OPTIONS");
        res.set_header("Access-Control-Allow-Headers",
                       "Content-Type, Connect-Protocol-Version, Connect-Timeout-Ms, "
                       "X-Request-Id, Authorization");
        res.set_header("Access-Control-Max-Age", "7200");
      }
      res.status = allowed ? 204 : 403;
      return httplib::Server::HandlerResponse::Handled;
    }
    return httplib::Server::HandlerResponse::Unhandled;
  });

  ServiceCore* core = core_;
  s.Get("/healthz", [core](const httplib::Request&, httplib::Response& res) {
    // Serving from its own tiers is serving: a redis tier that is down, or
    // a disk tier that could not be opened, is reported, not fatal.
    v1::HealthReport report;
    report.set_status(core->serving() ? "SERVING" : "NOT_SERVING");
    if (core->cache().has_redis()) report.set_redis(core->cache().redis_up() ? "UP" : "DOWN");
    if (const DiskTier& disk = core->cache().disk(); disk.configured()) {
      report.set_disk(disk.on() ? "UP" : "OFF");
      report.set_disk_problem(disk.problem());
    }
    res.status = core->serving() ? 200 : 503;
    res.set_content(v1::ToJson(report), kJson);
  });
  s.Get("/metrics", [core](const httplib::Request& req, httplib::Response& res) {
    if (const Status a = core->config().tokens.Check(req.get_header_value("Authorization"));
        !a.ok()) {
      return SendError(res, a);
    }
    res.set_content(core->MetricsText(), "text/plain; version=0.0.4; charset=utf-8");
  });
  s.Get("/examples", [](const httplib::Request&, httplib::Response& res) {
    std::string out = "{";
    bool first = true;
    for (const WebAsset& e : ExampleScenes()) {
      out += std::string(first ? "\n" : ",\n") + "\"" + e.path + "\": " + std::string(e.body);
      first = false;
    }
    res.set_content(out + "\n}\n", kJson);
  });
  for (const WebAsset& a : WebAssets()) {
    s.Get(a.path, [a](const httplib::Request&, httplib::Response& res) {
      res.set_header("Cache-Control", "no-cache");
      res.set_content(std::string(a.body), a.content_type);
    });
  }

  auto procedures = std::make_shared<std::map<std::string, Procedure>>(Procedures(core_));
  s.Post(R"(/fringe\.v1\.Renderer/(\w+))", [procedures](const httplib::Request& req,
                                                        httplib::Response& res) {
    const std::string name = req.matches[1];
    const auto it = procedures->find(name);
    if (it == procedures->end()) {
      return SendError(res, UnimplementedError("no method fringe.v1.Renderer/" + name));
    }
    Call call;
    call.transport = "http";
    call.request_id = req.get_header_value("X-Request-Id");
    call.authorization = req.get_header_value("Authorization");
    const StatusOr<Deadline> deadline = DeadlineOf(req, &call);
    if (!deadline.ok()) return SendError(res, deadline.status());
    const std::string type = MediaType(req);
    if (type == kJson) {
      if (!it->second.unary) {
        res.status = 415;
        res.set_content(ErrorJson(UnimplementedError(
                            name + " streams its replies: POST it as application/connect+json")),
                        kJson);
        return;
      }
      // A unary call (a long ComputeWdf, a whole image) stops, like a
      // stream, when its client goes away.
      auto peer = std::make_shared<PeerSocket>(req.remote_addr, req.remote_port, req.local_port);
      call.client_gone = [d = *deadline, peer] { return d.passed() || peer->Gone(); };
      std::string reply;
      const Status st = deadline->Judge(it->second.unary(req.body, call, &reply));
      if (!st.ok()) return SendError(res, st);
      res.set_content(reply, kJson);
      return;
    }
    if (type == kConnectJson) {
      if (!it->second.stream) {
        res.status = 415;
        res.set_content(
            ErrorJson(UnimplementedError(name + " is unary: POST it as application/json")), kJson);
        return;
      }
      StatusOr<std::string> json = Unenvelope(req.body);
      auto procedure = it->second.stream;
      res.status = 200;
      res.set_chunked_content_provider(
          kConnectJson, [procedure, json = std::move(json), call, d = *deadline](
                            std::size_t, httplib::DataSink& sink) mutable {
            Status st = json.status();
            if (json.ok()) {
              st = d.Judge(procedure(*json, call, [&sink](const google::protobuf::Message& m) {
                const std::string e = ConnectEnvelope(0, v1::ToJson(m, true));
                return sink.write(e.data(), e.size());
              }));
            }
            const std::string end = ConnectEnvelope(
                kEndStream, st.ok() ? std::string("{}") : "{\"error\": " + ErrorJson(st) + "}");
            sink.write(end.data(), end.size());
            sink.done();
            return true;
          });
      return;
    }
    res.status = 415;
    res.set_content(
        ErrorJson(InvalidArgumentError(
            "the body must be JSON, sent with Content-Type: application/json (a unary call, "
            "or Render answered whole) or application/connect+json (a stream: Render, "
            "RenderRays, RenderSweep), got " +
            (req.has_header("Content-Type") ? "'" + req.get_header_value("Content-Type") + "'"
                                            : std::string("no Content-Type")))),
        kJson);
  });
}

}  // namespace fringe::server
