#include "load.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <mutex>
#include <sstream>
#include <thread>

#include "fringe/base/status.h"

namespace fringe::client {
namespace {

using Clock = std::chrono::steady_clock;

// gRPC's codes are the core's (status.h numbers them alike).
const char* CodeName(grpc::StatusCode c) {
  return StatusCodeName(static_cast<StatusCode>(static_cast<int>(c)));
}

double Percentile(std::vector<double>& v, double p) {
  if (v.empty()) return 0;
  const std::size_t k = std::min(v.size() - 1, static_cast<std::size_t>(p * (v.size() - 1) + 0.5));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

}  // namespace

long long LoadReport::unexpected() const {
  long long n = 0;
  for (const auto& [code, count] : outcomes) {
    if (code != "OK" && code != "RESOURCE_EXHAUSTED" && code != "UNAVAILABLE") n += count;
  }
  return n;
}

std::string LoadReport::ToJson() const {
  std::ostringstream o;
  o << "{\n  \"calls\": " << calls << ",\n  \"seconds\": " << seconds
    << ",\n  \"rendersPerSecond\": "
    << (seconds > 0 ? outcomes.count("OK") ? outcomes.at("OK") / seconds : 0 : 0)
    << ",\n  \"latencyMs\": {\"p50\": " << p50_ms << ", \"p90\": " << p90_ms
    << ", \"p99\": " << p99_ms << ", \"max\": " << max_ms << "},\n  \"floats\": " << floats
    << ",\n  \"outcomes\": {";
  bool first = true;
  for (const auto& [code, count] : outcomes) {
    o << (first ? "" : ", ") << "\"" << code << "\": " << count;
    first = false;
  }
  o << "},\n  \"unexpected\": " << unexpected() << "\n}\n";
  return o.str();
}

LoadReport RunLoad(const LoadConfig& config, const std::shared_ptr<grpc::Channel>& channel,
                   const std::function<void(grpc::ClientContext*)>& prepare) {
  const auto start = Clock::now();
  const auto stop =
      start + std::chrono::milliseconds(static_cast<long long>(config.seconds * 1000));
  std::mutex mu;
  LoadReport report;
  std::vector<double> latencies;
  std::vector<std::thread> threads;
  for (int i = 0; i < config.clients; ++i) {
    threads.emplace_back([&, i] {
      auto stub = v1::Renderer::NewStub(channel);
      for (std::size_t k = static_cast<std::size_t>(i); Clock::now() < stop; ++k) {
        v1::RenderRequest request;
        *request.mutable_scene() = config.scenes[k % config.scenes.size()];
        grpc::ClientContext ctx;
        ctx.set_deadline(
            std::chrono::system_clock::now() +
            std::chrono::milliseconds(static_cast<long long>(config.call_timeout_s * 1000)));
        if (prepare) prepare(&ctx);
        const auto t0 = Clock::now();
        auto reader = stub->Render(&ctx, request);
        long long floats = 0;
        for (v1::RenderResponse r; reader->Read(&r);) {
          if (r.has_chunk())
            floats += static_cast<long long>(r.chunk().data().size() / sizeof(float));
        }
        const grpc::Status s = reader->Finish();
        const double ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
        std::lock_guard lock(mu);
        ++report.calls;
        ++report.outcomes[CodeName(s.error_code())];
        if (s.ok()) {
          latencies.push_back(ms);
          report.floats += floats;
        } else if (s.error_code() == grpc::StatusCode::RESOURCE_EXHAUSTED ||
                   s.error_code() == grpc::StatusCode::UNAVAILABLE) {
          std::this_thread::sleep_for(std::chrono::milliseconds(20));  // back off a little
        }
      }
    });
  }
  for (std::thread& t : threads) t.join();
  report.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  report.p50_ms = Percentile(latencies, 0.5);
  report.p90_ms = Percentile(latencies, 0.9);
  report.p99_ms = Percentile(latencies, 0.99);
  report.max_ms = latencies.empty() ? 0 : *std::max_element(latencies.begin(), latencies.end());
  return report;
}

}  // namespace fringe::client
