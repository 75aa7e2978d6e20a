#include "redis_tier.h"

#include <hiredis/hiredis.h>
#include <spdlog/spdlog.h>
#include <zlib.h>

#include <cstring>
#include <memory>

namespace fringe::server {
namespace {

constexpr char kPacked[4] = {'F', 'Z', '1', '\0'};  // then the raw size, 8 bytes

std::string EntryKey(const std::string& hash) { return "fringe:wdf:" + hash; }
std::string LeaseKey(const std::string& hash) { return "fringe:lease:" + hash; }

struct ReplyDeleter {
  void operator()(redisReply* r) const { freeReplyObject(r); }
};
using Reply = std::unique_ptr<redisReply, ReplyDeleter>;

timeval Timeval(int ms) { return {ms / 1000, (ms % 1000) * 1000}; }

}  // namespace

StatusOr<RedisAddress> ParseRedisUrl(const std::string& url) {
  const std::string scheme = "redis://";
  auto bad = [&](const std::string& why) {
    return InvalidArgumentError("--cache-redis must be redis://[:password@]host:port[/db], got '" +
                                url + "': " + why);
  };
  if (url.rfind(scheme, 0) != 0) return bad("no redis:// scheme");
  std::string rest = url.substr(scheme.size());
  RedisAddress a;
  if (const auto at = rest.rfind('@'); at != std::string::npos) {
    std::string auth = rest.substr(0, at);
    rest = rest.substr(at + 1);
    if (const auto colon = auth.find(':'); colon != std::string::npos)
      auth = auth.substr(colon + 1);
    a.password = auth;
  }
  if (const auto slash = rest.find('/'); slash != std::string::npos) {
    const std::string db = rest.substr(slash + 1);
    rest = rest.substr(0, slash);
    if (!db.empty()) {
      try {
        a.db = std::stoi(db);
      } catch (...) {
        return bad("the database must be a number");
      }
    }
  }
  const auto colon = rest.rfind(':');
  a.host = colon == std::string::npos ? rest : rest.substr(0, colon);
  if (colon != std::string::npos) {
    try {
      a.port = std::stoi(rest.substr(colon + 1));
    } catch (...) {
      return bad("the port must be a number");
    }
  }
  if (a.host.empty()) return bad("no host");
  if (a.port < 1 || a.port > 65535) return bad("the port must be 1..65535");
  return a;
}

std::string Compress(const std::string& raw) {
  uLongf n = compressBound(raw.size());
  std::string out(sizeof kPacked + 8 + n, '\0');
  std::memcpy(out.data(), kPacked, sizeof kPacked);
  const std::uint64_t size = raw.size();
  std::memcpy(out.data() + sizeof kPacked, &size, 8);
  compress2(reinterpret_cast<Bytef*>(out.data() + sizeof kPacked + 8), &n,
            reinterpret_cast<const Bytef*>(raw.data()), raw.size(), Z_BEST_SPEED);
  out.resize(sizeof kPacked + 8 + n);
  return out;
}

StatusOr<std::string> Decompress(const std::string& packed) {
  if (packed.size() < sizeof kPacked + 8 || std::memcmp(packed.data(), kPacked, sizeof kPacked)) {
    return DataLossError("not a compressed fringe entry");
  }
  std::uint64_t size = 0;
  std::memcpy(&size, packed.data() + sizeof kPacked, 8);
  if (size > (8ULL << 30)) return DataLossError("implausible entry size");
  std::string out(size, '\0');
  uLongf n = size;
  const int rc = uncompress(reinterpret_cast<Bytef*>(out.data()), &n,
                            reinterpret_cast<const Bytef*>(packed.data() + sizeof kPacked + 8),
                            packed.size() - sizeof kPacked - 8);
  if (rc != Z_OK || n != size) return DataLossError("the compressed entry does not inflate");
  return out;
}

StatusOr<std::unique_ptr<RedisTier>> RedisTier::Create(RedisConfig config) {
  FRINGE_ASSIGN_OR_RETURN(RedisAddress a, ParseRedisUrl(config.url));
  return std::unique_ptr<RedisTier>(new RedisTier(std::move(config), std::move(a)));
}

RedisTier::RedisTier(RedisConfig config, RedisAddress address)
    : config_(std::move(config)), address_(std::move(address)) {}

RedisTier::~RedisTier() {
  if (context_ != nullptr) redisFree(context_);
}

void RedisTier::Fail(const char* what) {
  ++errors_;
  const std::string why = context_ != nullptr && context_->err ? context_->errstr : what;
  if (context_ != nullptr) redisFree(context_);
  context_ = nullptr;
  next_attempt_ =
      std::chrono::steady_clock::now() + std::chrono::milliseconds(config_.reconnect_ms);
  if (!down_logged_) {
    spdlog::warn("redis cache tier {}:{} is down ({}): serving from memory and disk, reconnecting",
                 address_.host, address_.port, why);
    down_logged_ = true;
  }
}

redisContext* RedisTier::Connection() {
  if (context_ != nullptr) return context_;
  if (std::chrono::steady_clock::now() < next_attempt_) return nullptr;
  context_ =
      redisConnectWithTimeout(address_.host.c_str(), address_.port, Timeval(config_.timeout_ms));
  if (context_ == nullptr || context_->err) {
    Fail("cannot connect");
    return nullptr;
  }
  redisSetTimeout(context_, Timeval(config_.timeout_ms));
  auto ok = [&](redisReply* raw) {
    Reply r(raw);
    return r && r->type != REDIS_REPLY_ERROR;
  };
  if (!address_.password.empty() &&
      !ok(static_cast<redisReply*>(redisCommand(context_, "AUTH %s", address_.password.c_str())))) {
    Fail("AUTH refused");
    return nullptr;
  }
  if (address_.db != 0 &&
      !ok(static_cast<redisReply*>(redisCommand(context_, "SELECT %d", address_.db)))) {
    Fail("SELECT refused");
    return nullptr;
  }
  if (down_logged_) {
    spdlog::info("redis cache tier {}:{} is back", address_.host, address_.port);
    down_logged_ = false;
  }
  return context_;
}

RedisTier::Outcome RedisTier::Get(const std::string& hash, std::string* value) {
  std::lock_guard lock(mu_);
  redisContext* c = Connection();
  if (c == nullptr) return Outcome::kDown;
  const std::string key = EntryKey(hash);
  Reply r(static_cast<redisReply*>(redisCommand(c, "GET %b", key.data(), key.size())));
  if (!r || r->type == REDIS_REPLY_ERROR) {
    Fail("GET failed");
    return Outcome::kDown;
  }
  if (r->type != REDIS_REPLY_STRING) return Outcome::kMiss;
  value->assign(r->str, r->len);
  return Outcome::kHit;
}

bool RedisTier::Set(const std::string& hash, const std::string& value) {
  if (static_cast<long long>(value.size()) > config_.max_entry_bytes) return false;
  std::lock_guard lock(mu_);
  redisContext* c = Connection();
  if (c == nullptr) return false;
  const std::string key = EntryKey(hash);
  Reply r(static_cast<redisReply*>(
      config_.ttl_seconds > 0
          ? redisCommand(c, "SET %b %b EX %d", key.data(), key.size(), value.data(), value.size(),
                         config_.ttl_seconds)
          : redisCommand(c, "SET %b %b", key.data(), key.size(), value.data(), value.size())));
  if (!r || r->type == REDIS_REPLY_ERROR) {
    Fail("SET failed");
    return false;
  }
  return true;
}

bool RedisTier::TryLease(const std::string& hash, const std::string& owner) {
  std::lock_guard lock(mu_);
  redisContext* c = Connection();
  if (c == nullptr) return true;
  const std::string key = LeaseKey(hash);
  Reply r(
      static_cast<redisReply*>(redisCommand(c, "SET %b %b NX EX %d", key.data(), key.size(),
                                            owner.data(), owner.size(), config_.lease_seconds)));
  if (!r || r->type == REDIS_REPLY_ERROR) {
    Fail("SET NX failed");
    return true;
  }
  return r->type == REDIS_REPLY_STATUS;  // "OK"; nil when another holds it
}

void RedisTier::Release(const std::string& hash, const std::string& owner) {
  std::lock_guard lock(mu_);
  redisContext* c = Connection();
  if (c == nullptr) return;
  const std::string key = LeaseKey(hash);
  // Only the holder's own lease (it may have expired and passed on).
  Reply r(static_cast<redisReply*>(redisCommand(
      c, "EVAL %s 1 %b %b",
      "if redis.call('get', KEYS[1]) == ARGV[1] then return redis.call('del', KEYS[1]) end "
      "return 0",
      key.data(), key.size(), owner.data(), owner.size())));
  if (!r || r->type == REDIS_REPLY_ERROR) Fail("lease release failed");
}

void RedisTier::Clear() {
  std::lock_guard lock(mu_);
  redisContext* c = Connection();
  if (c == nullptr) return;
  std::string cursor = "0";
  do {
    Reply r(static_cast<redisReply*>(
        redisCommand(c, "SCAN %s MATCH fringe:wdf:* COUNT 1000", cursor.c_str())));
    if (!r || r->type != REDIS_REPLY_ARRAY || r->elements != 2) {
      Fail("SCAN failed");
      return;
    }
    cursor.assign(r->element[0]->str, r->element[0]->len);
    const redisReply* keys = r->element[1];
    for (std::size_t i = 0; i < keys->elements; ++i) {
      Reply d(static_cast<redisReply*>(
          redisCommand(c, "DEL %b", keys->element[i]->str, keys->element[i]->len)));
    }
  } while (cursor != "0");
}

bool RedisTier::up() {
  std::lock_guard lock(mu_);
  return Connection() != nullptr;
}

std::int64_t RedisTier::errors() const {
  std::lock_guard lock(mu_);
  return errors_;
}

}  // namespace fringe::server
