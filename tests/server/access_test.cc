// Access control and replicas: bearer tokens on gRPC and HTTP (health open),
// TLS on both, the listen-address rule, and a client spreading calls over
// two replicas and riding out one of them stopping. Servers on loopback.
#include <gtest/gtest.h>
#include <httplib.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "auth.h"
#include "channel.h"
#include "grpc/health/v1/health.grpc.pb.h"
#include "listen_address.h"
#include "test_server.h"

namespace fringe {
namespace {

namespace fs = std::filesystem;

const std::string kToken = "lab-token-0123456789abcdef";

fs::path TempDir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / (name + "-" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::string Write(const fs::path& path, const std::string& text) {
  std::ofstream(path) << text;
  return path.string();
}

TEST(TokenSet, LoadsTokensAndRefusesBadFiles) {
  const fs::path d = TempDir("fringe-tokens");
  auto ok = server::TokenSet::Load(
      Write(d / "ok", "# the lab's tokens\n\n" + kToken + "\n  second-token-abcdefghij  \n"));
  ASSERT_TRUE(ok.ok()) << ok.status();
  EXPECT_TRUE(ok->Accepts(kToken));
  EXPECT_TRUE(ok->Accepts("second-token-abcdefghij"));
  EXPECT_FALSE(ok->Accepts(kToken.substr(0, kToken.size() - 1)));
  EXPECT_FALSE(ok->Accepts(kToken + "x"));
  EXPECT_FALSE(ok->Accepts(""));
  EXPECT_EQ(server::TokenSet::Load((d / "missing").string()).status().code(),
            StatusCode::kNotFound);
  const auto empty = server::TokenSet::Load(Write(d / "empty", "# nothing\n"));
  EXPECT_EQ(empty.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(empty.status().message().find("no token"), std::string::npos);
  const auto short_token = server::TokenSet::Load(Write(d / "short", "abc\n"));
  EXPECT_EQ(short_token.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(short_token.status().message().find("at least 16"), std::string::npos);
  fs::remove_all(d);
}

TEST(TokenSet, ChecksTheAuthorizationHeader) {
  const server::TokenSet none;
  EXPECT_TRUE(none.Check("").ok());  // no tokens: no authentication
  const server::TokenSet t = server::TokenSet::Of({kToken});
  EXPECT_TRUE(t.Check("Bearer " + kToken).ok());
  EXPECT_TRUE(t.Check("bearer " + kToken).ok());
  for (const std::string& bad : std::vector<std::string>{
           std::string(), "Bearer wrong-token-0123456789", "Basic " + kToken, "Bearer", kToken}) {
    const Status s = t.Check(bad);
    EXPECT_EQ(s.code(), StatusCode::kUnauthenticated) << bad;
    EXPECT_FALSE(s.message().empty());
  }
}

TEST(Exposure, ANonLoopbackAddressNeedsTlsTokensOrAnExplicitFlag) {
  EXPECT_TRUE(server::CheckExposure("--listen", "127.0.0.1:50051", false, false, false).ok());
  EXPECT_TRUE(server::CheckExposure("--listen", "[::1]:50051", false, false, false).ok());
  EXPECT_TRUE(server::CheckExposure("--http-listen", "", false, false, false).ok());
  const Status open = server::CheckExposure("--http-listen", "0.0.0.0:8080", false, false, false);
  EXPECT_EQ(open.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(open.message().find("--http-listen 0.0.0.0:8080"), std::string::npos);
  EXPECT_NE(open.message().find("--allow-remote"), std::string::npos);
  EXPECT_TRUE(server::CheckExposure("--listen", "0.0.0.0:50051", true, false, false).ok());
  EXPECT_TRUE(server::CheckExposure("--listen", "0.0.0.0:50051", false, true, false).ok());
  EXPECT_TRUE(server::CheckExposure("--listen", "0.0.0.0:50051", false, false, true).ok());
}

TEST(ListenAddress, ParsesTheFormsAndRefusesTheRest) {
  const auto parsed = [](const std::string& text) {
    auto a = server::ParseListenAddress("--listen", text, true);
    return a.ok() ? a->ToString() : "error: " + a.status().message();
  };
  EXPECT_EQ(parsed("127.0.0.1:50051"), "127.0.0.1:50051");
  EXPECT_EQ(parsed("localhost:0"), "localhost:0");
  EXPECT_EQ(parsed("[::1]:65535"), "[::1]:65535");
  EXPECT_EQ(parsed("8080"), "127.0.0.1:8080");  // a port alone: loopback
  EXPECT_EQ(parsed("unix:/tmp/fringe.sock"), "unix:/tmp/fringe.sock");
  for (const char* bad :
       {"127.0.0.1:99999", "127.0.0.1:65536", "8080x", "127.0.0.1:80 ", "127.0.0.1:", ":8080",
        "::1:8080", "[::1:8080", "127.0.0.1:-1", "127.0.0.1:0x50", "", "unix:", "host name:80"}) {
    const auto a = server::ParseListenAddress("--listen", bad, true);
    ASSERT_FALSE(a.ok()) << "'" << bad << "' was taken as " << a->ToString();
    EXPECT_EQ(a.status().code(), StatusCode::kInvalidArgument) << bad;
    EXPECT_NE(a.status().message().find("--listen must be host:port"), std::string::npos)
        << a.status().message();
    EXPECT_NE(a.status().message().find(std::string("'") + bad + "'"), std::string::npos)
        << a.status().message();
  }
  EXPECT_NE(parsed("127.0.0.1:99999").find("past 65535"), std::string::npos);
  EXPECT_FALSE(server::ParseListenAddress("--http-listen", "unix:/tmp/x", false).ok());
}

TEST(ListenAddress, AnHttpPortInUseIsRefusedWithTheReason) {
  testing::TestServer first;
  const int port = first.StartHttp();
  ASSERT_GT(port, 0);
  server::HttpConfig config;
  config.listen = "127.0.0.1:" + std::to_string(port);
  server::HttpGateway second(&first.service(), config);
  const StatusOr<int> bound = second.Start();
  ASSERT_FALSE(bound.ok()) << "a second gateway bound port " << port;
  EXPECT_EQ(bound.status().code(), StatusCode::kUnavailable);
  EXPECT_NE(bound.status().message().find("--http-listen 127.0.0.1:" + std::to_string(port) +
                                          ": Address already in use"),
            std::string::npos)
      << bound.status().message();
}

server::ServiceConfig WithToken() {
  server::ServiceConfig c;
  c.tokens = server::TokenSet::Of({kToken});
  return c;
}

grpc::Status Info(v1::Renderer::Stub& stub, const std::string& token,
                  v1::ServerInfo* info = nullptr) {
  grpc::ClientContext ctx;
  if (!token.empty()) ctx.AddMetadata("authorization", "Bearer " + token);
  ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(10));
  v1::ServerInfo ignored;
  return stub.GetServerInfo(&ctx, v1::CacheStatsRequest(), info != nullptr ? info : &ignored);
}

TEST(Tokens, GrpcNeedsTheTokenButHealthStaysOpen) {
  testing::TestServer server(WithToken());
  auto stub = server.Stub();
  const grpc::Status none = Info(*stub, "");
  EXPECT_EQ(none.error_code(), grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_NE(none.error_message().find("bearer token"), std::string::npos);
  EXPECT_EQ(Info(*stub, "wrong-token-0123456789").error_code(), grpc::StatusCode::UNAUTHENTICATED);
  v1::ServerInfo info;
  EXPECT_TRUE(Info(*stub, kToken, &info).ok());
  EXPECT_TRUE(info.auth_required());  // and it says so
  // A render too: refused before any work.
  grpc::ClientContext ctx;
  v1::RenderRequest request;
  auto reader = stub->Render(&ctx, request);
  v1::RenderResponse ignored;
  while (reader->Read(&ignored)) {
  }
  EXPECT_EQ(reader->Finish().error_code(), grpc::StatusCode::UNAUTHENTICATED);
  // Health needs no token.
  auto health = grpc::health::v1::Health::NewStub(server.Channel());
  grpc::ClientContext hctx;
  grpc::health::v1::HealthCheckRequest hr;
  hr.set_service("fringe.v1.Renderer");
  grpc::health::v1::HealthCheckResponse hres;
  ASSERT_TRUE(health->Check(&hctx, hr, &hres).ok());
  EXPECT_EQ(hres.status(), grpc::health::v1::HealthCheckResponse::SERVING);
  // The refusals are counted by code.
  EXPECT_NE(server.service().MetricsText().find(
                R"(fringe_request_errors_total{code="UNAUTHENTICATED",rpc="GetServerInfo"} 2)"),
            std::string::npos);
}

TEST(Tokens, HttpNeedsTheTokenButHealthAndThePageStayOpen) {
  testing::TestServer server(WithToken());
  const int port = server.StartHttp();
  ASSERT_GT(port, 0);
  httplib::Client client("127.0.0.1", port);
  auto none = client.Post("/fringe.v1.Renderer/GetServerInfo", "{}", "application/json");
  ASSERT_TRUE(none);
  EXPECT_EQ(none->status, 401);
  EXPECT_NE(none->body.find("unauthenticated"), std::string::npos);
  const httplib::Headers auth = {{"Authorization", "Bearer " + kToken}};
  auto with = client.Post("/fringe.v1.Renderer/GetServerInfo", auth, "{}", "application/json");
  ASSERT_TRUE(with);
  EXPECT_EQ(with->status, 200);
  auto metrics = client.Get("/metrics");
  ASSERT_TRUE(metrics);
  EXPECT_EQ(metrics->status, 401);
  auto metrics_auth = client.Get("/metrics", auth);
  ASSERT_TRUE(metrics_auth);
  EXPECT_EQ(metrics_auth->status, 200);
  for (const char* open : {"/healthz", "/", "/dashboard.js"}) {
    auto r = client.Get(open);
    ASSERT_TRUE(r) << open;
    EXPECT_EQ(r->status, 200) << open;
  }
}

// A self-signed certificate for 127.0.0.1 and localhost, by the openssl tool.
struct Certificate {
  fs::path dir, cert, key;
};

Certificate MakeCertificate() {
  Certificate c;
  c.dir = TempDir("fringe-tls");
  c.cert = c.dir / "cert.pem";
  c.key = c.dir / "key.pem";
  const std::string cmd =
      "openssl req -x509 -newkey rsa:2048 -nodes -days 1 -subj /CN=localhost "
      "-addext subjectAltName=DNS:localhost,IP:127.0.0.1 -keyout " +
      c.key.string() + " -out " + c.cert.string() + " >/dev/null 2>&1";
  EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
  return c;
}

std::string ReadAll(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(Tls, GrpcAndHttpServeOverTlsAndRefusePlaintext) {
  const Certificate c = MakeCertificate();
  grpc::SslServerCredentialsOptions ssl;
  ssl.pem_key_cert_pairs.push_back({ReadAll(c.key), ReadAll(c.cert)});
  testing::TestServer server({}, grpc::SslServerCredentials(ssl));
  client::ChannelConfig secure{.servers = server.address(), .tls_ca = c.cert.string()};
  auto channel = client::MakeChannel(secure);
  ASSERT_TRUE(channel.ok()) << channel.status();
  auto stub = v1::Renderer::NewStub(*channel);
  const grpc::Status ok = Info(*stub, "");
  EXPECT_TRUE(ok.ok()) << ok.error_message();
  // Plaintext to a TLS port does not get through.
  client::ChannelConfig plain{.servers = server.address(), .max_attempts = 1};
  auto plain_stub = v1::Renderer::NewStub(*client::MakeChannel(plain));
  EXPECT_EQ(Info(*plain_stub, "").error_code(), grpc::StatusCode::UNAVAILABLE);
  // A client that trusts nothing of ours refuses the certificate.
  client::ChannelConfig untrusted{.servers = server.address(), .tls = true, .max_attempts = 1};
  auto untrusted_stub = v1::Renderer::NewStub(*client::MakeChannel(untrusted));
  EXPECT_FALSE(Info(*untrusted_stub, "").ok());

  server::HttpConfig http;
  http.tls_cert = c.cert.string();
  http.tls_key = c.key.string();
  const int port = server.StartHttp(http);
  ASSERT_GT(port, 0);
  httplib::SSLClient https("127.0.0.1", port);
  https.set_ca_cert_path(c.cert.string().c_str());
  https.enable_server_certificate_verification(true);
  auto health = https.Get("/healthz");
  ASSERT_TRUE(health) << httplib::to_string(health.error());
  EXPECT_EQ(health->status, 200);
  httplib::Client plaintext("127.0.0.1", port);
  plaintext.set_read_timeout(2, 0);
  auto refused = plaintext.Get("/healthz");
  EXPECT_TRUE(!refused || refused->status != 200);
  fs::remove_all(c.dir);
}

TEST(Tls, ABadCertificateIsRefusedAtStart) {
  const fs::path d = TempDir("fringe-badtls");
  testing::TestServer server;
  server::HttpGateway gateway(&server.service(),
                              {.listen = "127.0.0.1:0",
                               .tls_cert = Write(d / "cert.pem", "not a certificate"),
                               .tls_key = Write(d / "key.pem", "not a key")});
  const StatusOr<int> port = gateway.Start();
  EXPECT_EQ(port.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(port.status().message().find("--tls-cert"), std::string::npos);
  fs::remove_all(d);
}

// Requests a server has answered, by its metrics.
int Answered(testing::TestServer& s) {
  const std::string t = s.service().MetricsText();
  const std::string series = R"(fringe_requests_total{rpc="GetServerInfo",transport="grpc"} )";
  const auto at = t.find(series);
  return at == std::string::npos ? 0 : std::stoi(t.substr(at + series.size()));
}

TEST(Replicas, TheClientSpreadsCallsAndRidesOutAReplicaStopping) {
  auto a = std::make_unique<testing::TestServer>();
  auto b = std::make_unique<testing::TestServer>();
  const client::ChannelConfig config{.servers = a->address() + "," + b->address()};
  auto target = client::TargetFor(config.servers);
  ASSERT_TRUE(target.ok());
  EXPECT_EQ(target->rfind("ipv4:", 0), 0u) << *target;
  auto channel = client::MakeChannel(config);
  ASSERT_TRUE(channel.ok()) << channel.status();
  auto stub = v1::Renderer::NewStub(*channel);
  // Round-robin uses the replicas that are connected: until the second
  // connects, the first takes the calls.
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while ((Answered(*a) == 0 || Answered(*b) == 0) && std::chrono::steady_clock::now() < until) {
    ASSERT_TRUE(Info(*stub, "").ok());
  }
  const int a0 = Answered(*a), b0 = Answered(*b);
  ASSERT_GT(a0, 0);
  ASSERT_GT(b0, 0);
  for (int i = 0; i < 20; ++i) ASSERT_TRUE(Info(*stub, "").ok()) << i;
  EXPECT_GE(Answered(*a) - a0, 8);  // about half each
  EXPECT_GE(Answered(*b) - b0, 8);
  EXPECT_EQ(Answered(*a) - a0 + Answered(*b) - b0, 20);
  const int before = Answered(*a);
  b.reset();  // one replica goes away
  for (int i = 0; i < 20; ++i) {
    const grpc::Status s = Info(*stub, "");
    EXPECT_TRUE(s.ok()) << i << ": " << s.error_message();
  }
  EXPECT_EQ(Answered(*a) - before, 20);
}

TEST(Replicas, BadServerListsAreRefused) {
  EXPECT_EQ(client::TargetFor("127.0.0.1:1,").status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(client::TargetFor("127.0.0.1,127.0.0.1:2").status().code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(client::TargetFor("no-such-host.invalid:1,127.0.0.1:2").status().code(),
            StatusCode::kUnavailable);
  EXPECT_EQ(*client::TargetFor("localhost:50051"), "localhost:50051");  // one: gRPC resolves it
}

}  // namespace
}  // namespace fringe
