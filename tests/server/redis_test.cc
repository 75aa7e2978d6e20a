// The WDF cache's redis tier against a real redis-server (started and
// stopped here, on a loopback port): a WDF computed by one server is a hit
// on another, concurrent replicas compute it once (the lease), a corrupt
// entry is never served, and with redis killed both keep answering
// correctly, say so, and reconnect by themselves when it is back.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <hiredis/hiredis.h>
#include <httplib.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <thread>

#include "json.h"
#include "test_server.h"

namespace fringe {
namespace {

// A free loopback port (bound, read, released).
int FreePort() {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a);
  socklen_t n = sizeof a;
  getsockname(fd, reinterpret_cast<sockaddr*>(&a), &n);
  close(fd);
  return ntohs(a.sin_port);
}

// redis-server on 127.0.0.1:port, no persistence; killed by the destructor.
class RedisProcess {
 public:
  explicit RedisProcess(int port) : port_(port) { Start(); }
  ~RedisProcess() { Kill(); }
  void Start() {
    pid_ = fork();
    if (pid_ == 0) {
      const int null = open("/dev/null", O_WRONLY);
      dup2(null, 1);
      dup2(null, 2);
      const std::string p = std::to_string(port_);
      execlp("redis-server", "redis-server", "--port", p.c_str(), "--bind", "127.0.0.1", "--save",
             "", "--appendonly", "no", "--loglevel", "warning", "--enable-debug-command", "yes",
             nullptr);
      _exit(127);
    }
    for (int i = 0; i < 200 && !Ping(); ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(25));
  }
  void Kill() {
    if (pid_ <= 0) return;
    kill(pid_, SIGKILL);
    waitpid(pid_, nullptr, 0);
    pid_ = 0;
  }
  bool Ping() const { return Command("PING") == "PONG"; }
  // A command's string or status reply ("" for others).
  std::string Command(const std::string& cmd) const {
    redisContext* c = redisConnect("127.0.0.1", port_);
    std::string out;
    if (c != nullptr && !c->err) {
      auto* r = static_cast<redisReply*>(redisCommand(c, cmd.c_str()));
      if (r != nullptr && (r->type == REDIS_REPLY_STRING || r->type == REDIS_REPLY_STATUS)) {
        out.assign(r->str, r->len);
      }
      if (r != nullptr && r->type == REDIS_REPLY_INTEGER) out = std::to_string(r->integer);
      freeReplyObject(r);
    }
    if (c != nullptr) redisFree(c);
    return out;
  }
  std::string url() const { return "redis://127.0.0.1:" + std::to_string(port_); }

 private:
  int port_;
  pid_t pid_ = 0;
};

const char* kWdfScene = R"({
  "grating": {"amplitudeGrating": {"period": 20e-6, "width": 0.2e-3}},
  "spectrum": {"wavelengths": [500e-9, 550e-9, 600e-9]},
  "distance": 1.5e-3, "method": "WDF",
  "sensor": {"width": 100e-6, "pixelsX": 200}})";

v1::Scene Scene(const std::string& json) {
  v1::Scene s;
  EXPECT_EQ(v1::ParseJson(json, &s), "");
  return s;
}

server::ServiceConfig Replica(const std::string& url) {
  server::ServiceConfig c;
  c.cache.redis.url = url;
  c.cache.redis.reconnect_ms = 100;
  return c;
}

bool UsedTier(const testing::Rendered& r, const std::string& tier) {
  for (const std::string& t : r.result.metadata().cache().tiers()) {
    if (t == tier) return true;
  }
  return false;
}

const server::TierStats* Tier(const server::CacheStatsSnapshot& s, const std::string& name) {
  for (const server::TierStats& t : s.tiers) {
    if (t.name == name) return &t;
  }
  return nullptr;
}

TEST(Redis, AWdfComputedByOneReplicaIsAHitOnAnother) {
  RedisProcess redis(FreePort());
  ASSERT_TRUE(redis.Ping());
  testing::TestServer a(Replica(redis.url())), b(Replica(redis.url()));
  const testing::Rendered first = testing::Render(*a.Stub(), Scene(kWdfScene));
  ASSERT_TRUE(first.status.ok()) << first.status.error_message();
  EXPECT_GT(first.result.metadata().cache().misses(), 0);
  const testing::Rendered second = testing::Render(*b.Stub(), Scene(kWdfScene));
  ASSERT_TRUE(second.status.ok());
  EXPECT_TRUE(UsedTier(second, "redis")) << second.result.metadata().DebugString();
  EXPECT_EQ(second.pixels, first.pixels);
  EXPECT_EQ(b.service().cache().Stats().computations, 0);
  const server::CacheStatsSnapshot stats = b.service().cache().Stats();  // (Tier points into it)
  const server::TierStats* rb = Tier(stats, "redis");
  ASSERT_NE(rb, nullptr);
  EXPECT_GE(rb->hits, 1);
  EXPECT_TRUE(rb->available);
  // Stored compressed under the disk tier's content hash, with a TTL.
  EXPECT_NE(redis.Command("RANDOMKEY").rfind("fringe:wdf:", 0), std::string::npos);
  const std::string key = redis.Command("RANDOMKEY");
  EXPECT_GT(std::stoll(redis.Command("TTL " + key)), 0);
  // The metrics carry the tier.
  EXPECT_NE(b.service().MetricsText().find(R"(fringe_cache_available{tier="redis"} 1)"),
            std::string::npos);
}

// Issue 17: the other prepared objects go the same way: a LOW_RANK part
// and a scene's 4D WDF computed by one replica are redis hits on another,
// the same floats.
TEST(Redis, ALowRankPartAndA4DWdfComputedByOneReplicaAreHitsOnAnother) {
  RedisProcess redis(FreePort());
  ASSERT_TRUE(redis.Ping());
  testing::TestServer a(Replica(redis.url())), b(Replica(redis.url()));
  const v1::Scene disk = Scene(R"({"grating": {"circularAperture": {"diameter": 3e-4}},
      "distance": 0.02, "method": "WDF",
      "sensor": {"width": 1e-3, "height": 1e-3, "pixelsX": 24, "pixelsY": 24}})");
  const testing::Rendered first = testing::Render(*a.Stub(), disk);
  ASSERT_TRUE(first.status.ok()) << first.status.error_message();
  EXPECT_EQ(first.result.metadata().dimension(), "LOW_RANK");
  const testing::Rendered second = testing::Render(*b.Stub(), disk);
  ASSERT_TRUE(second.status.ok()) << second.status.error_message();
  EXPECT_TRUE(UsedTier(second, "redis")) << second.result.metadata().DebugString();
  EXPECT_EQ(second.pixels, first.pixels);

  v1::WdfRequest four;
  *four.mutable_scene() = disk;
  four.set_four_d(true);
  four.set_samples(12);
  v1::WdfResponse wa, wb;
  grpc::ClientContext ca, cb;
  ASSERT_TRUE(a.Stub()->ComputeWdf(&ca, four, &wa).ok());
  ASSERT_TRUE(b.Stub()->ComputeWdf(&cb, four, &wb).ok());
  EXPECT_EQ(wa.metadata().cache().misses(), 1);
  ASSERT_EQ(wb.metadata().cache().tiers_size(), 1);
  EXPECT_EQ(wb.metadata().cache().tiers(0), "redis");
  EXPECT_EQ(wb.values(), wa.values());
  EXPECT_EQ(b.service().cache().Stats().computations, 0);
}

TEST(Redis, ConcurrentReplicasComputeAWdfOnce) {
  RedisProcess redis(FreePort());
  testing::TestServer a(Replica(redis.url())), b(Replica(redis.url()));
  testing::Rendered ra, rb;
  std::thread ta([&] { ra = testing::Render(*a.Stub(), Scene(kWdfScene)); });
  std::thread tb([&] { rb = testing::Render(*b.Stub(), Scene(kWdfScene)); });
  ta.join();
  tb.join();
  ASSERT_TRUE(ra.status.ok()) << ra.status.error_code() << " " << ra.status.error_message();
  ASSERT_TRUE(rb.status.ok()) << rb.status.error_code() << " " << rb.status.error_message();
  EXPECT_EQ(ra.pixels, rb.pixels);
  // Each prepared WDF (one per key) computed by one replica only.
  const auto ca = a.service().cache().Stats().computations;
  const auto cb = b.service().cache().Stats().computations;
  // (Leases are deleted once the entry is written: every key is an entry.)
  const auto keys = std::stoll(redis.Command("DBSIZE"));
  EXPECT_EQ(ca + cb, keys) << ca << " + " << cb;
  EXPECT_GT(keys, 0);
}

TEST(Redis, ACorruptEntryIsNeverServed) {
  RedisProcess redis(FreePort());
  testing::TestServer a(Replica(redis.url()));
  const testing::Rendered first = testing::Render(*a.Stub(), Scene(kWdfScene));
  ASSERT_TRUE(first.status.ok());
  const std::string key = redis.Command("RANDOMKEY");
  ASSERT_EQ(redis.Command("SET " + key + " garbage"), "OK");
  testing::TestServer b(Replica(redis.url()));
  const testing::Rendered second = testing::Render(*b.Stub(), Scene(kWdfScene));
  ASSERT_TRUE(second.status.ok());
  EXPECT_EQ(second.pixels, first.pixels);
  EXPECT_GT(b.service().cache().Stats().computations, 0);
  EXPECT_GE(Tier(b.service().cache().Stats(), "redis")->corrupt, 1);
}

TEST(Redis, KilledMidRunBothKeepAnsweringAndReconnect) {
  const int port = FreePort();
  auto redis = std::make_unique<RedisProcess>(port);
  testing::TestServer a(Replica(redis->url())), b(Replica(redis->url()));
  const testing::Rendered before = testing::Render(*a.Stub(), Scene(kWdfScene));
  ASSERT_TRUE(before.status.ok());
  redis->Kill();
  // A new WDF on each: computed locally, correct, and quick (no waiting on redis).
  const std::string other = R"({
    "grating": {"amplitudeGrating": {"period": 25e-6, "width": 0.2e-3}},
    "spectrum": {"wavelengths": [550e-9]}, "distance": 2e-3, "method": "WDF",
    "sensor": {"width": 100e-6, "pixelsX": 200}})";
  for (testing::TestServer* s : {&a, &b}) {
    const auto start = std::chrono::steady_clock::now();
    const testing::Rendered r = testing::Render(*s->Stub(), Scene(other));
    EXPECT_TRUE(r.status.ok()) << r.status.error_message();
    EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 10);
    const testing::Rendered again = testing::Render(*s->Stub(), Scene(kWdfScene));
    ASSERT_TRUE(again.status.ok());
    EXPECT_EQ(again.pixels, before.pixels);
    const server::CacheStatsSnapshot stats = s->service().cache().Stats();
    const server::TierStats* t = Tier(stats, "redis");
    ASSERT_NE(t, nullptr);
    EXPECT_FALSE(t->available);
    EXPECT_GE(t->errors, 1);
  }
  EXPECT_NE(a.service().MetricsText().find(R"(fringe_cache_available{tier="redis"} 0)"),
            std::string::npos);
  // Health: still serving, and saying the shared tier is down.
  const int http = a.StartHttp();
  ASSERT_GT(http, 0);
  httplib::Client client("127.0.0.1", http);
  auto health = client.Get("/healthz");
  ASSERT_TRUE(health);
  EXPECT_EQ(health->status, 200);
  EXPECT_NE(health->body.find(R"("redis": "DOWN")"), std::string::npos) << health->body;
  // Back: the tier reconnects by itself and is written again.
  redis = std::make_unique<RedisProcess>(port);
  ASSERT_TRUE(redis->Ping());
  std::this_thread::sleep_for(std::chrono::milliseconds(250));  // past the reconnect interval
  EXPECT_TRUE(a.service().cache().redis_up());
  const std::string third = R"({
    "grating": {"amplitudeGrating": {"period": 30e-6, "width": 0.2e-3}},
    "spectrum": {"wavelengths": [550e-9]}, "distance": 2e-3, "method": "WDF",
    "sensor": {"width": 100e-6, "pixelsX": 200}})";
  ASSERT_TRUE(testing::Render(*a.Stub(), Scene(third)).status.ok());
  const testing::Rendered shared = testing::Render(*b.Stub(), Scene(third));
  ASSERT_TRUE(shared.status.ok());
  EXPECT_TRUE(UsedTier(shared, "redis"));
}

TEST(Redis, ASlowRedisIsSkippedWithinItsTimeout) {
  RedisProcess redis(FreePort());
  server::ServiceConfig config = Replica(redis.url());
  config.cache.redis.timeout_ms = 200;
  testing::TestServer a(config);
  ASSERT_TRUE(a.service().cache().redis_up());
  {
    // Warm the process's FFT plans (a first render measures them for seconds).
    testing::TestServer warm;
    ASSERT_TRUE(testing::Render(*warm.Stub(), Scene(kWdfScene)).status.ok());
  }
  // Redis stalls for 6 s (DEBUG SLEEP blocks its one thread): a render that
  // waited on it takes about 5.9 s, one that skipped it the render's own
  // time (0.3 s here, 2.6 s under ThreadSanitizer).
  std::thread stall([&] { redis.Command("DEBUG SLEEP 6"); });
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  const auto start = std::chrono::steady_clock::now();
  const testing::Rendered r = testing::Render(*a.Stub(), Scene(kWdfScene));
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  stall.join();
  ASSERT_TRUE(r.status.ok()) << r.status.error_message();
  EXPECT_LT(seconds, 4.5) << "the render waited on a stalled redis";
  EXPECT_GE(Tier(a.service().cache().Stats(), "redis")->errors, 1);
}

}  // namespace
}  // namespace fringe
