#include "disk_tier.h"

#include <signal.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <vector>

namespace fringe::server {
namespace {

namespace fs = std::filesystem;

constexpr char kTmp[] = ".tmp.";
constexpr auto kStaleTemporary = std::chrono::hours(1);

// A writer as its temporaries name it, "<pid>.<nonce>.<seq>.<host>": the
// nonce tells this process from an earlier one that had its pid (a
// container's server is pid 1 after every restart), the host one from
// another container or machine sharing the folder.
struct Writer {
  long pid = 0;  // 0: not a temporary of that form
  std::string nonce, host;
};

const Writer& Me() {
  static const Writer me = [] {
    Writer w;
    w.pid = static_cast<long>(getpid());
    w.nonce = std::to_string(std::random_device{}() & 0x7fffffffu);
    char host[256] = {0};
    gethostname(host, sizeof host - 1);
    w.host = host;
    return w;
  }();
  return me;
}

std::atomic<std::uint64_t> g_sequence{0};

Writer WriterOf(const std::string& name) {
  Writer w;
  const std::size_t at = name.find(kTmp);
  if (at == std::string::npos) return w;
  std::string parts[3];
  std::size_t from = at + sizeof kTmp - 1;
  for (std::string& part : parts) {
    const std::size_t dot = name.find('.', from);
    if (dot == std::string::npos) return w;
    part = name.substr(from, dot - from);
    from = dot + 1;
  }
  char* end = nullptr;
  const long pid = std::strtol(parts[0].c_str(), &end, 10);
  if (end == parts[0].c_str() || *end != '\0' || pid <= 0) return w;
  w.pid = pid;
  w.nonce = parts[1];
  w.host = name.substr(from);
  return w;
}

bool Running(long pid) {
  return pid > 0 && (kill(static_cast<pid_t>(pid), 0) == 0 || errno == EPERM);
}

// Whether a temporary is an unfinished write of a writer that stopped: of
// an earlier process with this pid, or of a process of this host that no
// longer runs; any temporary over an hour old.
bool Abandoned(const Writer& w, std::filesystem::file_time_type::duration age) {
  if (age > kStaleTemporary) return true;
  const Writer& me = Me();
  if (w.pid == 0 || w.host != me.host) return false;
  if (w.pid == me.pid) return w.nonce != me.nonce;
  return !Running(w.pid);
}

// Why `dir` cannot hold the tier ("" when it can): made, and a file written
// and removed there.
std::string Probe(const std::string& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) return ec.message();
  if (!fs::is_directory(dir, ec)) return "not a directory";
  const fs::path probe = fs::path(dir) / (".probe." + std::to_string(getpid()));
  {
    errno = 0;
    std::ofstream out(probe, std::ios::binary | std::ios::trunc);
    const int opened = errno;
    out << "fringe";
    out.flush();
    if (!out) {
      const int wrote = errno;
      fs::remove(probe, ec);
      const int why = opened != 0 ? opened : wrote != 0 ? wrote : EIO;
      return std::string("cannot write there: ") + std::strerror(why);
    }
  }
  fs::remove(probe, ec);
  if (ec) return "cannot remove a file there: " + ec.message();
  return "";
}

}  // namespace

DiskTier::DiskTier(DiskConfig config) : config_(std::move(config)) {
  if (config_.dir.empty()) return;
  config_.ttl_seconds = std::clamp(config_.ttl_seconds, 0LL, kMaxTtlSeconds);
  const std::string why = Probe(config_.dir);
  on_ = why.empty();
  if (!on_) {
    problem_ = "--cache-dir " + config_.dir + ": " + why;
    spdlog::error("{}: the disk tier is off (and FFTW's wisdom is not kept)", problem_);
    return;
  }
  std::lock_guard sweeping(sweep_mu_);
  Sweep();
}

std::string DiskTier::PathFor(const std::string& hash) const {
  return (fs::path(config_.dir) / hash.substr(0, 2) / (hash + ".wdf")).string();
}

bool DiskTier::Expired(fs::file_time_type used) const {
  return config_.ttl_seconds > 0 &&
         fs::file_time_type::clock::now() - used > std::chrono::seconds(config_.ttl_seconds);
}

bool DiskTier::Holds(const std::string& hash) const {
  if (!on_) return false;
  std::error_code ec;
  const auto used = fs::last_write_time(PathFor(hash), ec);
  return !ec && !Expired(used);
}

std::optional<std::string> DiskTier::Read(const std::string& hash) {
  if (!on_) return std::nullopt;
  const std::string path = PathFor(hash);
  std::error_code ec;
  if (config_.ttl_seconds > 0) {
    const auto used = fs::last_write_time(path, ec);
    if (ec) return std::nullopt;
    if (Expired(used)) {
      if (fs::remove(path, ec)) {
        std::lock_guard lock(mu_);
        ++evictions_;
      }
      return std::nullopt;
    }
  }
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) return std::nullopt;
  // One read of the whole file (a character iterator had cost a LOW_RANK
  // part's 10 MB about 20 ms).
  std::string data(static_cast<std::size_t>(std::max<std::streamoff>(0, in.tellg())), '\0');
  in.seekg(0);
  in.read(data.data(), static_cast<std::streamsize>(data.size()));
  if (!in) data.resize(static_cast<std::size_t>(std::max<std::streamsize>(0, in.gcount())));
  // Used now: the least recently used go first when over the bound.
  fs::last_write_time(path, fs::file_time_type::clock::now(), ec);
  return data;
}

void DiskTier::Write(const std::string& hash, const std::string& entry) {
  if (!on_) return;
  if (config_.max_bytes > 0 && static_cast<long long>(entry.size()) > config_.max_bytes) {
    spdlog::info("cache entry {} ({} bytes) is over --cache-disk-bytes {}: kept in memory only",
                 hash, entry.size(), config_.max_bytes);
    return;
  }
  const std::string path = PathFor(hash);
  std::error_code ec;
  fs::create_directories(fs::path(path).parent_path(), ec);
  const Writer& me = Me();
  const std::string tmp = path + kTmp + std::to_string(me.pid) + "." + me.nonce + "." +
                          std::to_string(g_sequence++) + "." + me.host;
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out.write(entry.data(), static_cast<std::streamsize>(entry.size()));
    out.flush();
    if (!out) {
      spdlog::warn("cannot write cache file {} (disk full or unwritable?): serving from memory",
                   tmp);
      fs::remove(tmp, ec);
      return;
    }
  }
  const bool replaces = fs::exists(path, ec);
  fs::rename(tmp, path, ec);  // atomic: readers see the old file or the whole new one
  if (ec) {
    spdlog::warn("cannot rename cache file into {}: {}", path, ec.message());
    fs::remove(tmp, ec);
    return;
  }
  bool sweep = false;
  {
    std::lock_guard lock(mu_);
    if (!replaces) {
      bytes_ += static_cast<std::int64_t>(entry.size());
      ++entries_;
    }
    written_since_sweep_ += static_cast<std::int64_t>(entry.size());
    const bool over = config_.max_bytes > 0 &&
                      (bytes_ > config_.max_bytes || written_since_sweep_ > config_.max_bytes / 10);
    const bool due = config_.ttl_seconds > 0 && std::chrono::steady_clock::now() - last_sweep_ >
                                                    std::chrono::seconds(config_.ttl_seconds) / 10;
    sweep = over || due;
  }
  // One sweep at a time, outside mu_: a writer finding one under way goes on.
  if (sweep) {
    std::unique_lock sweeping(sweep_mu_, std::try_to_lock);
    if (sweeping.owns_lock()) Sweep();
  }
}

void DiskTier::Remove(const std::string& hash) {
  std::error_code ec;
  if (on_) fs::remove(PathFor(hash), ec);
}

void DiskTier::Clear() {
  if (!on_) return;
  std::lock_guard sweeping(sweep_mu_);
  std::error_code ec;
  for (auto it = fs::directory_iterator(config_.dir, ec); !ec && it != fs::directory_iterator();
       it.increment(ec)) {
    fs::remove_all(it->path(), ec);
  }
  std::lock_guard lock(mu_);
  bytes_ = entries_ = written_since_sweep_ = 0;
}

DiskTier::Usage DiskTier::usage() const {
  Usage u;
  if (!on_) return u;
  std::error_code ec;
  for (auto it = fs::recursive_directory_iterator(config_.dir, ec);
       !ec && it != fs::recursive_directory_iterator(); it.increment(ec)) {
    std::error_code fe;  // a file removed meanwhile is skipped, not the end of the scan
    if (!it->is_regular_file(fe) || it->path().extension() != ".wdf") continue;
    const std::uintmax_t size = it->file_size(fe);
    if (fe) continue;
    ++u.entries;
    u.bytes += static_cast<std::int64_t>(size);
  }
  std::lock_guard lock(mu_);
  u.evictions = evictions_;
  u.swept = swept_;
  return u;
}

void DiskTier::Sweep() {
  struct File {
    fs::path path;
    fs::file_time_type used;
    std::int64_t bytes;
  };
  std::vector<File> files;
  const auto now = fs::file_time_type::clock::now();
  std::error_code ec;
  std::int64_t swept = 0, expired = 0;
  for (auto it = fs::recursive_directory_iterator(config_.dir, ec);
       !ec && it != fs::recursive_directory_iterator(); it.increment(ec)) {
    std::error_code fe;
    if (!it->is_regular_file(fe)) continue;
    const std::string name = it->path().filename().string();
    const auto used = it->last_write_time(fe);
    if (fe) continue;
    if (name.find(kTmp) != std::string::npos) {
      if (Abandoned(WriterOf(name), now - used) && fs::remove(it->path(), fe)) ++swept;
      continue;
    }
    if (it->path().extension() != ".wdf") continue;
    if (Expired(used)) {
      if (fs::remove(it->path(), fe)) ++expired;
      continue;
    }
    const std::uintmax_t size = it->file_size(fe);
    if (fe) continue;
    files.push_back({it->path(), used, static_cast<std::int64_t>(size)});
  }
  std::int64_t bytes = 0, evicted = 0;
  for (const File& f : files) bytes += f.bytes;
  if (config_.max_bytes > 0 && bytes > config_.max_bytes) {
    std::sort(files.begin(), files.end(),
              [](const File& a, const File& b) { return a.used < b.used; });
    for (const File& f : files) {
      if (bytes <= config_.max_bytes) break;
      std::error_code fe;
      if (fs::remove(f.path, fe)) {
        bytes -= f.bytes;
        ++evicted;
      }
    }
  }
  if (swept > 0) {
    spdlog::info("cache dir {}: removed {} unfinished temporary files of stopped writers",
                 config_.dir, swept);
  }
  if (expired > 0) {
    spdlog::info("cache dir {}: removed {} entries unused for --cache-disk-ttl-seconds {}",
                 config_.dir, expired, config_.ttl_seconds);
  }
  if (evicted > 0) {
    spdlog::info(
        "cache dir {}: removed the {} least recently used entries to stay within "
        "--cache-disk-bytes {}",
        config_.dir, evicted, config_.max_bytes);
  }
  std::lock_guard lock(mu_);
  swept_ += swept;
  evictions_ += expired + evicted;
  bytes_ = bytes;
  entries_ = static_cast<std::int64_t>(files.size()) - evicted;
  written_since_sweep_ = 0;
  last_sweep_ = std::chrono::steady_clock::now();
}

}  // namespace fringe::server
