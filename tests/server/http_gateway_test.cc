// The HTTP/JSON gateway against the gRPC service over one core: a real
// server on ephemeral loopback ports, Connect unary and streaming calls
// through cpp-httplib's client, the same answers and error messages as
// gRPC, CORS, health, metrics and the embedded dashboard.
#include <google/protobuf/struct.pb.h>
#include <google/protobuf/util/json_util.h>
#include <gtest/gtest.h>
#include <httplib.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <fstream>
#include <sstream>
#include <thread>

#include "json.h"
#include "mask_cases.h"
#include "test_server.h"

namespace fringe {
namespace {

const char* kSlitScene = R"({
  "grating": {"slit": {"width": 100e-6}}, "distance": 0.05,
  "sensor": {"width": 2e-3, "pixelsX": 256}})";

const char* kWdfScene = R"({
  "grating": {"amplitudeGrating": {"period": 20e-6, "width": 0.2e-3}},
  "spectrum": {"wavelengths": [500e-9, 550e-9, 600e-9]},
  "distance": 1.5e-3, "method": "WDF",
  "sensor": {"width": 100e-6, "pixelsX": 200}})";

const char* kBadDistance = R"({
  "grating": {"slit": {"width": 100e-6}}, "distance": 0,
  "sensor": {"width": 2e-3, "pixelsX": 256}})";

v1::Scene SceneOf(const std::string& json) {
  v1::Scene s;
  EXPECT_EQ(v1::ParseJson(json, &s), "");
  return s;
}

std::string RequestJson(const std::string& scene_json, const std::string& extra = "") {
  return "{\"scene\": " + scene_json + (extra.empty() ? "" : ", " + extra) + "}";
}

google::protobuf::Struct JsonObject(const std::string& json) {
  google::protobuf::Struct s;
  EXPECT_TRUE(google::protobuf::util::JsonStringToMessage(json, &s).ok()) << json;
  return s;
}

std::string Field(const google::protobuf::Struct& s, const std::string& name) {
  const auto it = s.fields().find(name);
  return it == s.fields().end() ? "" : it->second.string_value();
}

std::vector<float> Floats(const std::string& bytes) {
  std::vector<float> v(bytes.size() / sizeof(float));
  std::memcpy(v.data(), bytes.data(), v.size() * sizeof(float));
  return v;
}

using server::ConnectEnvelope;

struct Envelopes {
  std::vector<std::string> messages;  // JSON of each message
  std::string end;                    // the end-of-stream message
  bool well_formed = true;
};

Envelopes Split(const std::string& body) {
  Envelopes e;
  std::size_t at = 0;
  while (at + 5 <= body.size()) {
    const unsigned char flags = static_cast<unsigned char>(body[at]);
    std::uint32_t n = 0;
    for (int i = 0; i < 4; ++i) n = (n << 8) | static_cast<unsigned char>(body[at + 1 + i]);
    if (at + 5 + n > body.size()) break;
    std::string payload = body.substr(at + 5, n);
    at += 5 + n;
    if (flags & 0x02) {
      e.end = payload;
      e.well_formed = at == body.size();
      return e;
    }
    e.messages.push_back(std::move(payload));
  }
  e.well_formed = false;
  return e;
}

class Gateway : public ::testing::Test {
 protected:
  void Start(server::ServiceConfig config = {}, server::HttpConfig http = {}) {
    server_ = std::make_unique<testing::TestServer>(std::move(config));
    port_ = server_->StartHttp(std::move(http));
    ASSERT_GT(port_, 0);
    client_ = std::make_unique<httplib::Client>("127.0.0.1", port_);
    client_->set_read_timeout(120, 0);
  }
  void SetUp() override { Start(); }

  httplib::Result Post(const std::string& method, const std::string& body,
                       const char* type = "application/json") {
    return client_->Post(("/fringe.v1.Renderer/" + method).c_str(), body, type);
  }

  std::unique_ptr<testing::TestServer> server_;
  std::unique_ptr<httplib::Client> client_;
  int port_ = 0;
};

TEST_F(Gateway, UnaryRenderGivesTheSameImageAndDiagnosticsAsGrpc) {
  const testing::Rendered g = testing::Render(*server_->Stub(), SceneOf(kSlitScene));
  ASSERT_TRUE(g.status.ok()) << g.status.error_message();
  auto res = Post("Render", RequestJson(kSlitScene, "\"png\": true"));
  ASSERT_TRUE(res);
  ASSERT_EQ(res->status, 200) << res->body;
  EXPECT_EQ(res->get_header_value("Content-Type"), "application/json");
  v1::RenderReply reply;
  ASSERT_EQ(v1::ParseJson(res->body, &reply), "");
  EXPECT_EQ(reply.result().metadata().method(), g.result.metadata().method());
  EXPECT_EQ(reply.result().metadata().reason(), g.result.metadata().reason());
  EXPECT_EQ(reply.result().metadata().fresnel_number(), g.result.metadata().fresnel_number());
  EXPECT_EQ(reply.result().metadata().estimated_error(), g.result.metadata().estimated_error());
  EXPECT_EQ(reply.result().info().width(), 256);
  EXPECT_EQ(Floats(reply.data()), g.pixels);  // the same core, bit for bit
  // The display PNG: a real PNG of the sensor's size.
  const std::string& png = reply.result().png();
  ASSERT_GT(png.size(), 24u);
  EXPECT_EQ(png.substr(1, 3), "PNG");
  const auto be32 = [&](std::size_t at) {
    return (static_cast<unsigned char>(png[at]) << 24) |
           (static_cast<unsigned char>(png[at + 1]) << 16) |
           (static_cast<unsigned char>(png[at + 2]) << 8) | static_cast<unsigned char>(png[at + 3]);
  };
  EXPECT_EQ(be32(16), 256u);  // IHDR width
  EXPECT_EQ(be32(20), 1u);    // height
}

TEST_F(Gateway, ImageMasksThroughHttpEqualTheirBuiltInTwins) {
  // The JSON a dashboard sends: the PNG bytes base64 in the scene.
  const auto render = [&](const v1::Scene& scene) {
    auto res = Post("Render", RequestJson(v1::ToJson(scene)));
    EXPECT_TRUE(res);
    v1::RenderReply reply;
    if (res) {
      EXPECT_EQ(res->status, 200) << res->body;
      EXPECT_EQ(v1::ParseJson(res->body, &reply), "");
    }
    return Floats(reply.data());
  };
  for (const testing::MaskCase& c : testing::MaskCases()) {
    const std::vector<float> mask = render(c.mask), twin = render(c.twin);
    ASSERT_EQ(mask.size(), 64u * 64u) << c.name;
    EXPECT_LT(testing::RelativeL2(mask, twin), c.twin.tolerance()) << c.name;
  }
}

TEST_F(Gateway, OmitFloatsLeavesOnlyThePicture) {
  auto res = Post("Render", RequestJson(kSlitScene, "\"png\": true, \"omitFloats\": true"));
  ASSERT_TRUE(res);
  ASSERT_EQ(res->status, 200) << res->body;
  v1::RenderReply reply;
  ASSERT_EQ(v1::ParseJson(res->body, &reply), "");
  EXPECT_TRUE(reply.data().empty());
  EXPECT_EQ(reply.result().info().float_count(), 0);
  EXPECT_FALSE(reply.result().png().empty());
}

TEST_F(Gateway, StreamingRenderSendsProgressTheResultAndTheChunks) {
  const testing::Rendered g = testing::Render(*server_->Stub(), SceneOf(kWdfScene));
  ASSERT_TRUE(g.status.ok());
  auto res = Post("Render", ConnectEnvelope(0, RequestJson(kWdfScene)), "application/connect+json");
  ASSERT_TRUE(res);
  ASSERT_EQ(res->status, 200);
  EXPECT_EQ(res->get_header_value("Content-Type"), "application/connect+json");
  const Envelopes e = Split(res->body);
  ASSERT_TRUE(e.well_formed);
  EXPECT_EQ(JsonObject(e.end).fields().count("error"), 0u) << e.end;
  int progress = 0, results = 0;
  std::string data;
  for (const std::string& m : e.messages) {
    v1::RenderResponse r;
    ASSERT_EQ(v1::ParseJson(m, &r), "");
    progress += r.has_progress();
    if (r.has_result()) {
      ++results;
      EXPECT_EQ(r.result().metadata().method(), v1::WDF);
      EXPECT_EQ(progress > 0, true) << "progress comes before the result";
    }
    if (r.has_chunk()) data += r.chunk().data();
  }
  EXPECT_GT(progress, 0);
  EXPECT_EQ(results, 1);
  EXPECT_EQ(Floats(data), g.pixels);
}

// Issue 19: RenderSweep over Connect: info, then each plane's header and
// floats (those gRPC sends), then the summary; a bad range in the end
// message, as gRPC words it.
TEST_F(Gateway, AStreamedSweepSendsThePlanesGrpcSends) {
  const std::string axis =
      R"("axis": {"parameter": "DISTANCE", "first": 1e-3, "last": 2e-3, "count": 3})";
  v1::SweepRequest request;
  ASSERT_EQ(v1::ParseJson(RequestJson(kWdfScene, axis), &request), "");
  grpc::ClientContext ctx;
  auto reader = server_->Stub()->RenderSweep(&ctx, request);
  v1::SweepResponse r;
  std::vector<std::string> grpc_planes;
  while (reader->Read(&r)) {
    if (r.has_plane()) grpc_planes.emplace_back();
    if (r.has_chunk()) grpc_planes.back() += r.chunk().data();
  }
  ASSERT_TRUE(reader->Finish().ok());
  auto res = Post("RenderSweep", ConnectEnvelope(0, RequestJson(kWdfScene, axis)),
                  "application/connect+json");
  ASSERT_TRUE(res);
  ASSERT_EQ(res->status, 200);
  const Envelopes e = Split(res->body);
  ASSERT_TRUE(e.well_formed);
  EXPECT_EQ(JsonObject(e.end).fields().count("error"), 0u) << e.end;
  int infos = 0, summaries = 0;
  std::vector<std::string> planes;
  for (const std::string& m : e.messages) {
    v1::SweepResponse s;
    ASSERT_EQ(v1::ParseJson(m, &s), "");
    infos += s.has_info();
    summaries += s.has_summary();
    if (s.has_plane()) {
      EXPECT_EQ(s.plane().index(), static_cast<int>(planes.size()));
      planes.emplace_back();
    }
    if (s.has_chunk()) planes.back() += s.chunk().data();
  }
  EXPECT_EQ(infos, 1);
  EXPECT_EQ(summaries, 1);
  ASSERT_EQ(planes.size(), 3u);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(Floats(planes[i]), Floats(grpc_planes[i])) << i;
  auto bad =
      Post("RenderSweep", ConnectEnvelope(0, RequestJson(kWdfScene, R"("axis": {"count": 0})")),
           "application/connect+json");
  ASSERT_TRUE(bad);
  const Envelopes b = Split(bad->body);
  ASSERT_TRUE(b.well_formed);
  const google::protobuf::Struct end = JsonObject(b.end);
  const auto& error = end.fields().at("error").struct_value();
  EXPECT_EQ(Field(error, "code"), "invalid_argument");
  EXPECT_EQ(Field(error, "message"), "axis.count must be 1..4096, got 0");
}

TEST_F(Gateway, ErrorsCarryGrpcsCodeAndMessage) {
  // The gRPC answer for the same bad scene.
  grpc::ClientContext ctx;
  v1::RenderRequest request;
  *request.mutable_scene() = SceneOf(kBadDistance);
  auto reader = server_->Stub()->Render(&ctx, request);
  v1::RenderResponse ignored;
  while (reader->Read(&ignored)) {
  }
  const grpc::Status grpc_status = reader->Finish();
  ASSERT_EQ(grpc_status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);

  auto res = Post("Render", RequestJson(kBadDistance));
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 400);
  const google::protobuf::Struct err = JsonObject(res->body);
  EXPECT_EQ(Field(err, "code"), "invalid_argument");
  EXPECT_EQ(Field(err, "message"), grpc_status.error_message());

  // Streaming: the error is in the end-of-stream message.
  auto streamed =
      Post("Render", ConnectEnvelope(0, RequestJson(kBadDistance)), "application/connect+json");
  ASSERT_TRUE(streamed);
  EXPECT_EQ(streamed->status, 200);
  const Envelopes e = Split(streamed->body);
  ASSERT_TRUE(e.well_formed);
  EXPECT_TRUE(e.messages.empty());
  const google::protobuf::Struct end = JsonObject(e.end);
  const auto& error = end.fields().at("error").struct_value();
  EXPECT_EQ(Field(error, "code"), "invalid_argument");
  EXPECT_EQ(Field(error, "message"), grpc_status.error_message());
}

TEST_F(Gateway, BadRequestsAreRefusedWithClearErrors) {
  auto unknown_field = Post("Render", R"({"scene": {"distanse": 1}})");
  ASSERT_TRUE(unknown_field);
  EXPECT_EQ(unknown_field->status, 400);
  EXPECT_EQ(Field(JsonObject(unknown_field->body), "code"), "invalid_argument");
  EXPECT_NE(Field(JsonObject(unknown_field->body), "message").find("distanse"), std::string::npos);

  auto not_json = Post("ComputeWdf", "{not json");
  ASSERT_TRUE(not_json);
  EXPECT_EQ(not_json->status, 400);

  auto unknown_method = Post("Paint", "{}");
  ASSERT_TRUE(unknown_method);
  EXPECT_EQ(unknown_method->status, 501);
  EXPECT_EQ(Field(JsonObject(unknown_method->body), "code"), "unimplemented");

  auto wrong_type = Post("GetServerInfo", "{}", "text/plain");
  ASSERT_TRUE(wrong_type);
  EXPECT_EQ(wrong_type->status, 415);
  EXPECT_NE(Field(JsonObject(wrong_type->body), "message")
                .find("sent with Content-Type: application/json (a unary call"),
            std::string::npos)
      << wrong_type->body;
  EXPECT_NE(Field(JsonObject(wrong_type->body), "message").find("got 'text/plain'"),
            std::string::npos);
  // (issue 20) A scene posted without its {"scene": ...} wrapper is told so.
  auto bare = Post("Render", kSlitScene);
  ASSERT_TRUE(bare);
  EXPECT_EQ(bare->status, 400);
  EXPECT_NE(Field(JsonObject(bare->body), "message")
                .find("is a field of \"scene\", not of the request: the body is {\"scene\""),
            std::string::npos)
      << bare->body;
  // A misspelt method is listed with the valid ones, in the request's own path.
  auto magic = Post("Plan", R"({"scene": {"method": "MAGIC"}})");
  ASSERT_TRUE(magic);
  EXPECT_EQ(magic->status, 400);
  EXPECT_NE(Field(JsonObject(magic->body), "message")
                .find(R"(Plan request: scene.method must be "AUTO", "WDF")"),
            std::string::npos)
      << magic->body;

  auto rays_unary = Post("RenderRays", RequestJson(kSlitScene));
  ASSERT_TRUE(rays_unary);
  EXPECT_EQ(rays_unary->status, 415);
  EXPECT_NE(rays_unary->body.find("application/connect+json"), std::string::npos);

  auto bad_envelope = Post("Render", std::string("\0\0\0\0\x09{}", 7), "application/connect+json");
  ASSERT_TRUE(bad_envelope);
  const Envelopes e = Split(bad_envelope->body);
  ASSERT_TRUE(e.well_formed);
  EXPECT_EQ(Field(JsonObject(e.end).fields().at("error").struct_value(), "code"),
            "invalid_argument");
}

TEST_F(Gateway, ConnectTimeoutMsGivesDeadlineExceeded) {
  // 2D FRESNEL over 200 wavelengths (as the gRPC cancellation test): many
  // seconds of work, stopped between wavelengths once the deadline passes.
  const std::string slow = R"({
      "grating": {"circularAperture": {"diameter": 0.5e-3}}, "distance": 0.05,
      "method": "FRESNEL", "spectrum": {"band": {"min": 4e-7, "max": 7e-7, "count": 200}},
      "sensor": {"width": 2e-3, "height": 2e-3, "pixelsX": 256, "pixelsY": 256}})";
  // Warm up first (FFTW planning before the first wavelength is not interruptible).
  (void)client_->Post("/fringe.v1.Renderer/Render", {{"Connect-Timeout-Ms", "3000"}},
                      RequestJson(slow, "\"omitFloats\": true"), "application/json");
  const httplib::Headers timeout = {{"Connect-Timeout-Ms", "300"}};
  const auto start = std::chrono::steady_clock::now();
  auto res =
      client_->Post("/fringe.v1.Renderer/Render", timeout, RequestJson(slow), "application/json");
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 504) << res->body;
  EXPECT_EQ(Field(JsonObject(res->body), "code"), "deadline_exceeded");
  EXPECT_LT(seconds, 10);
  auto bad = client_->Post("/fringe.v1.Renderer/GetServerInfo", {{"Connect-Timeout-Ms", "soon"}},
                           "{}", "application/json");
  ASSERT_TRUE(bad);
  EXPECT_EQ(bad->status, 400);
  EXPECT_NE(Field(JsonObject(bad->body), "message").find("Connect-Timeout-Ms"), std::string::npos);
}

TEST(GatewayLimits, ABusyServerAnswers429WithResourceExhausted) {
  server::ServiceConfig config;
  config.max_concurrent_renders = 0;  // every render is over the limit
  testing::TestServer server(config);
  const int port = server.StartHttp();
  ASSERT_GT(port, 0);
  httplib::Client client("127.0.0.1", port);
  auto res = client.Post("/fringe.v1.Renderer/Render", RequestJson(kSlitScene), "application/json");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 429);
  const google::protobuf::Struct err = JsonObject(res->body);
  EXPECT_EQ(Field(err, "code"), "resource_exhausted");
  EXPECT_NE(Field(err, "message").find("max-concurrent-renders"), std::string::npos);
}

TEST_F(Gateway, UnaryMethodsMatchGrpc) {
  grpc::ClientContext ctx;
  v1::WdfRequest wr;
  *wr.mutable_scene() = SceneOf(kWdfScene);
  wr.set_samples(128);
  v1::WdfResponse over_grpc;
  ASSERT_TRUE(server_->Stub()->ComputeWdf(&ctx, wr, &over_grpc).ok());
  auto res = Post("ComputeWdf", RequestJson(kWdfScene, "\"samples\": 128"));
  ASSERT_TRUE(res);
  ASSERT_EQ(res->status, 200) << res->body;
  v1::WdfResponse over_http;
  ASSERT_EQ(v1::ParseJson(res->body, &over_http), "");
  EXPECT_EQ(over_http.samples_x(), over_grpc.samples_x());
  EXPECT_EQ(over_http.samples_u(), over_grpc.samples_u());
  EXPECT_EQ(over_http.values(), over_grpc.values());

  // The dry run over HTTP: the plan gRPC gives for the same scene.
  grpc::ClientContext plan_ctx;
  v1::PlanRequest pr;
  *pr.mutable_scene() = SceneOf(kWdfScene);
  v1::RenderPlan plan_grpc;
  ASSERT_TRUE(server_->Stub()->Plan(&plan_ctx, pr, &plan_grpc).ok());
  auto planned = Post("Plan", RequestJson(kWdfScene, ""));
  ASSERT_TRUE(planned);
  ASSERT_EQ(planned->status, 200) << planned->body;
  v1::RenderPlan plan_http;
  ASSERT_EQ(v1::ParseJson(planned->body, &plan_http), "");
  EXPECT_EQ(plan_http.choice().method(), plan_grpc.choice().method());
  EXPECT_EQ(plan_http.choice().reason(), plan_grpc.choice().reason());
  ASSERT_EQ(plan_http.passes_size(), plan_grpc.passes_size());
  EXPECT_EQ(plan_http.passes(0).grating_samples_x(), plan_grpc.passes(0).grating_samples_x());
  EXPECT_EQ(plan_http.error_budget_total(), plan_grpc.error_budget_total());

  auto info = Post("GetServerInfo", "{}");
  ASSERT_TRUE(info);
  v1::ServerInfo si;
  ASSERT_EQ(v1::ParseJson(info->body, &si), "");
  EXPECT_EQ(si.version(), FRINGE_VERSION);

  auto stats = Post("GetCacheStats", "");  // an empty body is the empty message
  ASSERT_TRUE(stats);
  EXPECT_EQ(stats->status, 200);
  v1::CacheStats cs;
  ASSERT_EQ(v1::ParseJson(stats->body, &cs), "");
  ASSERT_GE(cs.tiers_size(), 1);
  EXPECT_EQ(cs.tiers(0).name(), "memory");
}

TEST_F(Gateway, RaysStreamOverConnect) {
  // The same rays as over gRPC (the sampler is seeded).
  grpc::ClientContext ctx;
  v1::RaysRequest rr;
  *rr.mutable_scene() = SceneOf(kWdfScene);
  rr.set_count(1000);
  auto reader = server_->Stub()->RenderRays(&ctx, rr);
  std::size_t over_grpc = 0;
  for (v1::RaysResponse r; reader->Read(&r);) {
    if (r.has_batch()) over_grpc += static_cast<std::size_t>(r.batch().x_size());
  }
  ASSERT_TRUE(reader->Finish().ok());
  ASSERT_GT(over_grpc, 900u);
  auto res = Post("RenderRays", ConnectEnvelope(0, RequestJson(kWdfScene, "\"count\": 1000")),
                  "application/connect+json");
  ASSERT_TRUE(res);
  const Envelopes e = Split(res->body);
  ASSERT_TRUE(e.well_formed);
  EXPECT_EQ(JsonObject(e.end).fields().count("error"), 0u) << e.end;
  std::size_t rays = 0;
  bool metadata = false;
  for (const std::string& m : e.messages) {
    v1::RaysResponse r;
    ASSERT_EQ(v1::ParseJson(m, &r), "");
    metadata |= r.has_metadata();
    if (r.has_batch()) rays += static_cast<std::size_t>(r.batch().x_size());
  }
  EXPECT_TRUE(metadata);
  EXPECT_EQ(rays, over_grpc);
}

TEST(GatewayCors, OnlyConfiguredOriginsAreAllowed) {
  testing::TestServer server;
  server::HttpConfig http;
  http.cors_origins = {"https://dash.lab.example"};
  const int port = server.StartHttp(http);
  ASSERT_GT(port, 0);
  httplib::Client client("127.0.0.1", port);
  const httplib::Headers good = {{"Origin", "https://dash.lab.example"},
                                 {"Access-Control-Request-Method", "POST"}};
  const httplib::Headers bad = {{"Origin", "https://elsewhere.example"},
                                {"Access-Control-Request-Method", "POST"}};
  auto preflight = client.Options("/fringe.v1.Renderer/Render", good);
  ASSERT_TRUE(preflight);
  EXPECT_EQ(preflight->status, 204);
  EXPECT_EQ(preflight->get_header_value("Access-Control-Allow-Origin"), "https://dash.lab.example");
  EXPECT_NE(preflight->get_header_value("Access-Control-Allow-Headers").find("Content-Type"),
            std::string::npos);
  auto refused = client.Options("/fringe.v1.Renderer/Render", bad);
  ASSERT_TRUE(refused);
  EXPECT_EQ(refused->status, 403);
  EXPECT_FALSE(refused->has_header("Access-Control-Allow-Origin"));
  auto call = client.Post("/fringe.v1.Renderer/GetServerInfo", good, "{}", "application/json");
  ASSERT_TRUE(call);
  EXPECT_EQ(call->get_header_value("Access-Control-Allow-Origin"), "https://dash.lab.example");
  auto other = client.Post("/fringe.v1.Renderer/GetServerInfo", bad, "{}", "application/json");
  ASSERT_TRUE(other);
  EXPECT_FALSE(other->has_header("Access-Control-Allow-Origin"));
}

TEST_F(Gateway, HealthFollowsTheServingState) {
  auto up = client_->Get("/healthz");
  ASSERT_TRUE(up);
  EXPECT_EQ(up->status, 200);
  EXPECT_EQ(Field(JsonObject(up->body), "status"), "SERVING");
  server_->service().set_serving(false);
  auto down = client_->Get("/healthz");
  ASSERT_TRUE(down);
  EXPECT_EQ(down->status, 503);
  EXPECT_EQ(Field(JsonObject(down->body), "status"), "NOT_SERVING");
}

// The value of one sample line of the Prometheus text ("name{labels} value").
double Sample(const std::string& text, const std::string& series) {
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    if (line.rfind(series + " ", 0) == 0) return std::stod(line.substr(series.size() + 1));
  }
  return -1;
}

// A unary call whose client goes away is cancelled, as a stream's is: the
// slot is freed long before the work would end (it had run to its end).
TEST_F(Gateway, AUnaryCallWhoseClientWentAwayIsCancelled) {
  // 2D FRESNEL over 256 wavelengths: many seconds of work, in steps the
  // cancel flag is checked between.
  const std::string scene = R"({
      "grating": {"circularAperture": {"diameter": 0.5e-3}}, "distance": 0.05,
      "method": "FRESNEL", "spectrum": {"band": {"min": 4e-7, "max": 7e-7, "count": 256}},
      "sensor": {"width": 2e-3, "height": 2e-3, "pixelsX": 256, "pixelsY": 256}})";
  const std::string body = RequestJson(scene);
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  ASSERT_GE(fd, 0);
  sockaddr_in to{};
  to.sin_family = AF_INET;
  to.sin_port = htons(static_cast<std::uint16_t>(port_));
  to.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ASSERT_EQ(connect(fd, reinterpret_cast<sockaddr*>(&to), sizeof to), 0);
  const std::string request =
      "POST /fringe.v1.Renderer/Render HTTP/1.1\r\nHost: 127.0.0.1\r\n"
      "Content-Type: application/json\r\nContent-Length: " +
      std::to_string(body.size()) + "\r\n\r\n" + body;
  ASSERT_EQ(send(fd, request.data(), request.size(), 0), static_cast<ssize_t>(request.size()));
  const auto start = std::chrono::steady_clock::now();
  while (server_->service().in_flight() == 0 &&
         std::chrono::steady_clock::now() - start < std::chrono::seconds(10)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ASSERT_EQ(server_->service().in_flight(), 1) << "the render did not start";
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  close(fd);
  const auto closed = std::chrono::steady_clock::now();
  while (server_->service().in_flight() > 0 &&
         std::chrono::steady_clock::now() - closed < std::chrono::seconds(60)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  EXPECT_EQ(server_->service().in_flight(), 0);
  auto m = client_->Get("/metrics");
  ASSERT_TRUE(m);
  EXPECT_EQ(Sample(m->body, R"(fringe_request_errors_total{code="CANCELLED",rpc="Render"})"), 1)
      << "the render was not cancelled when its client left";
  EXPECT_LE(Sample(m->body, R"(fringe_render_seconds_count{method="FRESNEL"})"), 0);  // absent: -1
}

TEST_F(Gateway, MetricsCountRequestsErrorsRenderTimesAndTheCache) {
  for (int i = 0; i < 2; ++i) {  // the second WDF render is a memory hit
    auto r = Post("Render", RequestJson(kWdfScene, "\"omitFloats\": true"));
    ASSERT_TRUE(r);
    ASSERT_EQ(r->status, 200);
  }
  ASSERT_TRUE(Post("Render", RequestJson(kBadDistance)));
  const testing::Rendered g = testing::Render(*server_->Stub(), SceneOf(kSlitScene));
  ASSERT_TRUE(g.status.ok());
  auto m = client_->Get("/metrics");
  ASSERT_TRUE(m);
  ASSERT_EQ(m->status, 200);
  EXPECT_NE(m->get_header_value("Content-Type").find("text/plain"), std::string::npos);
  const std::string& t = m->body;
  EXPECT_EQ(Sample(t, R"(fringe_requests_total{rpc="Render",transport="http"})"), 3);
  EXPECT_EQ(Sample(t, R"(fringe_requests_total{rpc="Render",transport="grpc"})"), 1);
  EXPECT_EQ(Sample(t, R"(fringe_request_errors_total{code="INVALID_ARGUMENT",rpc="Render"})"), 1);
  EXPECT_EQ(Sample(t, R"(fringe_render_seconds_count{method="WDF"})"), 2);
  EXPECT_EQ(Sample(t, R"(fringe_render_seconds_count{method="FRESNEL"})"), 1);
  EXPECT_GE(Sample(t, R"(fringe_cache_hits_total{tier="memory"})"), 1);
  EXPECT_GE(Sample(t, R"(fringe_cache_misses_total{tier="memory"})"), 1);
  EXPECT_GT(Sample(t, R"(fringe_cache_bytes{tier="memory"})"), 0);
  EXPECT_EQ(Sample(t, "fringe_renders_in_flight"), 0);
}

TEST_F(Gateway, ServesTheDashboardAndTheExampleScenes) {
  auto page = client_->Get("/");
  ASSERT_TRUE(page);
  EXPECT_EQ(page->status, 200);
  EXPECT_NE(page->body.find("<title>Fringe</title>"), std::string::npos);
  EXPECT_NE(page->get_header_value("Content-Type").find("text/html"), std::string::npos);
  auto js = client_->Get("/dashboard.js");
  ASSERT_TRUE(js);
  EXPECT_EQ(js->status, 200);
  EXPECT_NE(js->get_header_value("Content-Type").find("javascript"), std::string::npos);
  auto examples = client_->Get("/examples");
  ASSERT_TRUE(examples);
  ASSERT_EQ(examples->status, 200);
  const google::protobuf::Struct all = JsonObject(examples->body);
  ASSERT_EQ(all.fields().count("slit"), 1u);
  // Each example is the committed file, as a scene the server accepts.
  std::ifstream f(std::string(FRINGE_EXAMPLES_DIR) + "/slit.json");
  std::stringstream committed;
  committed << f.rdbuf();
  std::string served;
  ASSERT_TRUE(
      google::protobuf::util::MessageToJsonString(all.fields().at("slit").struct_value(), &served)
          .ok());
  v1::Scene a, b;
  ASSERT_EQ(v1::ParseJson(served, &a), "");
  ASSERT_EQ(v1::ParseJson(committed.str(), &b), "");
  EXPECT_EQ(a.SerializeAsString(), b.SerializeAsString());
  auto missing = client_->Get("/nothing-here");
  ASSERT_TRUE(missing);
  EXPECT_EQ(missing->status, 404);
}

}  // namespace
}  // namespace fringe
