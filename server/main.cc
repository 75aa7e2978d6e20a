// fringe-server: the gRPC rendering service (fringe.v1.Renderer), with
// standard health checking and server reflection. Listens on loopback by
// default; SIGTERM or SIGINT drains in-flight work and exits 0.
#include <grpcpp/ext/proto_server_reflection_plugin.h>
#include <grpcpp/grpcpp.h>
#include <grpcpp/health_check_service_interface.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <atomic>
#include <chrono>
#include <csignal>
#include <fstream>
#include <iostream>
#include <sstream>
#include <thread>

#include "auth.h"
#include "fringe/base/scratch_pool.h"
#include "fringe/wave/fft.h"
#include "http_gateway.h"
#include "listen_address.h"
#include "redis_tier.h"
#include "renderer_service.h"

namespace {

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void WritePortFile(const std::string& path, int port) {
  if (path.empty()) return;
  std::ofstream(path + ".tmp") << port << "\n";
  std::rename((path + ".tmp").c_str(), path.c_str());
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"fringe-server: diffraction rendering over gRPC"};
  app.set_version_flag("--version", std::string(FRINGE_VERSION));
  std::string listen = "127.0.0.1:50051", port_file, http_listen, http_port_file;
  fringe::server::HttpConfig http;
  bool allow_remote = false;
  double drain_seconds = 30;
  fringe::server::ServiceConfig config;
  app.add_option("--listen", listen,
                 "address to listen on: host:port, [v6]:port, a port alone (loopback) or unix:PATH "
                 "(loopback by default; port 0 picks one; a port in use fails the start)")
      ->capture_default_str();
  app.add_option("--port-file", port_file, "write the bound port to this file once listening");
  app.add_option("--cache-dir", config.cache.disk.dir,
                 "directory of the WDF cache's disk tier (survives restarts; also FFTW's wisdom)");
  app.add_option("--cache-disk-bytes", config.cache.disk.max_bytes,
                 "the disk tier's bound, bytes: the least recently used entries go (0: none)")
      ->capture_default_str();
  app.add_option("--cache-disk-ttl-seconds", config.cache.disk.ttl_seconds,
                 "disk entries unused this long are removed (0: never)")
      ->capture_default_str();
  app.add_option("--cache-bytes", config.cache.memory_bytes, "memory tier of the WDF cache, bytes")
      ->capture_default_str();
  app.add_option("--cache-redis", config.cache.redis.url,
                 "shared WDF cache tier for replicas: redis://[:password@]host:port[/db]");
  app.add_option("--cache-redis-ttl-seconds", config.cache.redis.ttl_seconds,
                 "redis entries expire after this long (0: never)")
      ->capture_default_str();
  app.add_option("--cache-redis-max-entry-bytes", config.cache.redis.max_entry_bytes,
                 "larger (compressed) WDFs are not put in redis")
      ->capture_default_str();
  app.add_option("--cache-redis-timeout-ms", config.cache.redis.timeout_ms,
                 "connect and command timeout; slower counts as down")
      ->capture_default_str();
  app.add_option("--cache-redis-lease-seconds", config.cache.redis.lease_seconds,
                 "how long a replica computing a WDF holds its lease (others wait for it)")
      ->capture_default_str();
  app.add_option("--threads", config.threads, "worker threads per render (0: all cores)")
      ->capture_default_str();
  std::size_t scratch_bytes = std::size_t{256} << 20;
  app.add_option("--scratch-bytes", scratch_bytes,
                 "idle wave-solver windows and image buffers kept for the next render, bytes "
                 "(repeated sizes reuse their pages; 0: none kept)")
      ->capture_default_str();
  app.add_option("--max-pixels", config.limits.max_pixels, "largest sensor, pixels")
      ->capture_default_str();
  app.add_option("--max-wavelengths", config.limits.max_wavelengths, "most wavelengths per scene")
      ->capture_default_str();
  app.add_option("--max-wdf-bytes", config.limits.max_wdf_bytes,
                 "phase-space memory of one WDF render, bytes")
      ->capture_default_str();
  app.add_option("--max-grating-samples", config.limits.max_grating_samples,
                 "grating samples per axis")
      ->capture_default_str();
  app.add_option("--max-window-samples", config.limits.max_window_samples,
                 "a wave solver's padded computation window, samples (2D: both axes)")
      ->capture_default_str();
  app.add_option("--max-rays", config.max_rays, "most rays per request")->capture_default_str();
  app.add_option("--max-concurrent-renders", config.max_concurrent_renders,
                 "renders at once; more get RESOURCE_EXHAUSTED")
      ->capture_default_str();
  app.add_option("--drain-seconds", drain_seconds, "on SIGTERM, wait this long for work in flight")
      ->capture_default_str();
  std::string tls_cert, tls_key, token_file;
  int max_connection_age_s = 300;
  app.add_option("--tls-cert", tls_cert, "PEM certificate (chain): serve gRPC and HTTP over TLS");
  app.add_option("--tls-key", tls_key, "PEM private key of --tls-cert");
  app.add_option("--auth-token-file", token_file,
                 "bearer tokens, one per line: every call but health needs one");
  app.add_option("--max-connection-age-seconds", max_connection_age_s,
                 "close client connections after this long (with a grace period), so that load "
                 "rebalances across replicas (0: never)")
      ->capture_default_str();
  app.add_flag("--allow-remote", allow_remote,
               "listen on a non-loopback address without TLS or tokens");
  app.add_option("--http-listen", http_listen,
                 "also serve HTTP/JSON (Connect), /metrics, /healthz and the dashboard here: "
                 "host:port, or a port alone for loopback (off by default; port 0 picks one)");
  app.add_option("--http-port-file", http_port_file,
                 "write the bound HTTP port to this file once listening");
  app.add_option("--http-cors-origin", http.cors_origins,
                 "an origin whose browser pages may call the HTTP API (repeatable; * for any)");
  app.add_option("--http-threads", http.threads, "HTTP worker threads")->capture_default_str();
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  // Malformed or out-of-range addresses fail here, before anything starts.
  const fringe::StatusOr<fringe::server::ListenAddress> grpc_address =
      fringe::server::ParseListenAddress("--listen", listen, true);
  if (!grpc_address.ok()) {
    std::cerr << "fringe-server: " << grpc_address.status().message() << "\n";
    return 2;
  }
  listen = grpc_address->ToString();
  if (!http_listen.empty()) {
    const auto http_address =
        fringe::server::ParseListenAddress("--http-listen", http_listen, false);
    if (!http_address.ok()) {
      std::cerr << "fringe-server: " << http_address.status().message() << "\n";
      return 2;
    }
    http_listen = http_address->ToString();
  }
  if (tls_cert.empty() != tls_key.empty()) {
    std::cerr << "fringe-server: --tls-cert and --tls-key go together\n";
    return 2;
  }
  const bool tls = !tls_cert.empty();
  config.tls = tls;
  config.http = !http_listen.empty();
  if (!token_file.empty()) {
    auto tokens = fringe::server::TokenSet::Load(token_file);
    if (!tokens.ok()) {
      std::cerr << "fringe-server: " << tokens.status().message() << "\n";
      return 2;
    }
    config.tokens = *std::move(tokens);
  }
  for (const auto& [flag, address] :
       {std::pair<std::string, std::string>{"--listen", listen}, {"--http-listen", http_listen}}) {
    const fringe::Status exposed =
        fringe::server::CheckExposure(flag, address, tls, config.tokens.enabled(), allow_remote);
    if (!exposed.ok()) {
      std::cerr << "fringe-server: " << exposed.message() << "\n";
      return 2;
    }
  }
  if (!config.cache.redis.url.empty()) {
    const auto redis = fringe::server::ParseRedisUrl(config.cache.redis.url);
    if (!redis.ok()) {
      std::cerr << "fringe-server: " << redis.status().message() << "\n";
      return 2;
    }
    if (config.cache.redis.ttl_seconds < 0 || config.cache.redis.timeout_ms < 1 ||
        config.cache.redis.lease_seconds < 1 || config.cache.redis.max_entry_bytes < 1) {
      std::cerr << "fringe-server: --cache-redis-ttl-seconds must be >= 0, the redis timeout, "
                   "lease and entry size >= 1\n";
      return 2;
    }
  }
  if (max_connection_age_s < 0) {
    std::cerr << "fringe-server: --max-connection-age-seconds must be >= 0\n";
    return 2;
  }
  if (config.max_concurrent_renders < 1 || config.limits.max_pixels < 1 ||
      config.limits.max_wavelengths < 1 || config.limits.max_wdf_bytes < 1 || config.max_rays < 1 ||
      config.cache.memory_bytes < 0 || config.cache.disk.max_bytes < 0 ||
      config.cache.disk.ttl_seconds < 0 ||
      config.cache.disk.ttl_seconds > fringe::server::kMaxTtlSeconds) {
    std::cerr << "fringe-server: limits must be >= 1 (--cache-bytes and --cache-disk-bytes >= 0, "
                 "--cache-disk-ttl-seconds 0.."
              << fringe::server::kMaxTtlSeconds << ")\n";
    return 2;
  }

  spdlog::set_default_logger(spdlog::stderr_color_mt("fringe-server"));

  // Memory that reaches a plateau, and renders that reuse their pages
  // (large blocks mapped whole; the solvers' windows and an image's planes
  // and pixels pooled within --scratch-bytes).
  fringe::ConfigureRenderMemory(scratch_bytes);

  // A full disk (or a file-size limit) must fail the cache write, not kill
  // the server; a peer that closed its socket likewise.
  std::signal(SIGXFSZ, SIG_IGN);
  std::signal(SIGPIPE, SIG_IGN);

  // Handle SIGTERM / SIGINT in this thread only.
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGTERM);
  sigaddset(&signals, SIGINT);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);

  // The cache's tiers open here: a cache dir that cannot be written turns
  // the disk tier off (logged, and reported by health), the server serves on.
  fringe::server::ServiceCore core(config);
  const fringe::server::DiskTier& disk = core.cache().disk();
  // FFTW's wisdom lives beside the WDF cache: a restarted server plans its
  // sizes at once (a first 2D render: 0.46 s -> 0.017 s).
  const std::string wisdom = disk.on() ? config.cache.disk.dir + "/fftw.wisdom" : "";
  if (!wisdom.empty()) {
    const auto loaded = fringe::LoadFftWisdom(wisdom);
    if (!loaded.ok()) spdlog::warn("{}: planning afresh", loaded.status().message());
  }

  fringe::server::RendererService service(&core);
  grpc::EnableDefaultHealthCheckService(true);
  grpc::reflection::InitProtoReflectionServerBuilderPlugin();
  grpc::ServerBuilder builder;
  int port = 0;
  std::shared_ptr<grpc::ServerCredentials> credentials = grpc::InsecureServerCredentials();
  if (tls) {
    const std::string cert = ReadFile(tls_cert), key = ReadFile(tls_key);
    if (cert.empty() || key.empty()) {
      std::cerr << "fringe-server: cannot read --tls-cert " << tls_cert << " or --tls-key "
                << tls_key << "\n";
      return 2;
    }
    grpc::SslServerCredentialsOptions ssl;
    ssl.pem_key_cert_pairs.push_back({key, cert});
    credentials = grpc::SslServerCredentials(ssl);
  }
  if (max_connection_age_s > 0) {
    builder.AddChannelArgument(GRPC_ARG_MAX_CONNECTION_AGE_MS, max_connection_age_s * 1000);
    builder.AddChannelArgument(GRPC_ARG_MAX_CONNECTION_AGE_GRACE_MS, 30000);
  }
  // gRPC sets SO_REUSEPORT by default: a second server on the same port
  // would start and silently take half of the requests. A port in use fails.
  builder.AddChannelArgument(GRPC_ARG_ALLOW_REUSEPORT, 0);
  builder.SetMaxReceiveMessageSize(config.max_message_bytes);
  builder.AddListeningPort(listen, credentials, &port);
  builder.RegisterService(&service);
  std::unique_ptr<grpc::Server> server = builder.BuildAndStart();
  if (!server || (port == 0 && !grpc_address->unix_socket)) {
    std::cerr << "fringe-server: "
              << fringe::server::ExplainBindFailure("--listen", *grpc_address).message() << "\n";
    return 1;
  }
  // Both ports are bound before either is announced: a server that cannot
  // have its HTTP port stops here, having served nothing.
  std::unique_ptr<fringe::server::HttpGateway> gateway;
  int http_port = 0;
  if (!http_listen.empty()) {
    http.listen = http_listen;
    http.tls_cert = tls_cert;
    http.tls_key = tls_key;
    gateway = std::make_unique<fringe::server::HttpGateway>(&core, http);
    const fringe::StatusOr<int> bound = gateway->Start();
    if (!bound.ok()) {
      std::cerr << "fringe-server: " << bound.status().message() << "\n";
      server->Shutdown();
      return 1;
    }
    http_port = *bound;
  }
  server->GetHealthCheckService()->SetServingStatus("fringe.v1.Renderer", true);
  // The disk tier's health entry ("fringe.cache.disk"): NOT_SERVING when
  // --cache-dir cannot be written (the server serves from memory).
  if (disk.configured()) {
    server->GetHealthCheckService()->SetServingStatus("fringe.cache.disk", disk.on());
  }
  // The shared tier's own health entry ("fringe.cache.redis"): the server
  // serves from its own tiers while redis is down, and says so here.
  std::atomic<bool> stop_watch{false};
  std::thread redis_watch;
  if (core.cache().has_redis()) {
    redis_watch = std::thread([&] {
      while (!stop_watch) {
        server->GetHealthCheckService()->SetServingStatus("fringe.cache.redis",
                                                          core.cache().redis_up());
        for (int i = 0; i < 10 && !stop_watch; ++i) {
          std::this_thread::sleep_for(std::chrono::milliseconds(100));
        }
      }
    });
  }
  const std::string host = listen.substr(0, listen.rfind(':'));
  const std::string disk_line = !disk.configured() ? "off"
                                : disk.on()        ? config.cache.disk.dir
                                                   : "OFF (" + disk.problem() + ")";
  spdlog::info(
      "fringe-server {} listening on {}:{} ({}, {}; cache: {} bytes in memory, disk {}, redis {})",
      FRINGE_VERSION, host, port, tls ? "TLS" : "plaintext",
      config.tokens.enabled() ? "bearer tokens required" : "no authentication",
      config.cache.memory_bytes, disk_line,
      config.cache.redis.url.empty() ? "off" : config.cache.redis.url);
  WritePortFile(port_file, port);
  if (gateway) {
    spdlog::info("HTTP on {}:{} (dashboard /, Connect /fringe.v1.Renderer/*, /metrics, /healthz)",
                 http_listen.substr(0, http_listen.rfind(':')), http_port);
    WritePortFile(http_port_file, http_port);
  }

  int sig = 0;
  sigwait(&signals, &sig);
  spdlog::info("signal {}: draining {} render(s) in flight (up to {} s)", sig, core.in_flight(),
               drain_seconds);
  stop_watch = true;
  if (redis_watch.joinable()) redis_watch.join();
  server->GetHealthCheckService()->SetServingStatus(false);
  core.set_serving(false);
  server->Shutdown(std::chrono::system_clock::now() +
                   std::chrono::milliseconds(static_cast<long long>(drain_seconds * 1000)));
  if (gateway) gateway->Stop();
  if (!wisdom.empty()) {
    if (const fringe::Status saved = fringe::SaveFftWisdom(wisdom); !saved.ok()) {
      spdlog::warn("{}", saved.message());
    }
  }
  spdlog::info("stopped");
  return 0;
}
