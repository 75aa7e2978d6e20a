#include "disk_tier.h"

#include <signal.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <algorithm>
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

// The pid in "<hash>.wdf.tmp.<pid>.<random>", or 0.
pid_t WriterOf(const std::string& name) {
  const std::size_t at = name.find(kTmp);
  if (at == std::string::npos) return 0;
  try {
    return static_cast<pid_t>(std::stol(name.substr(at + sizeof kTmp - 1)));
  } catch (...) {
    return 0;
  }
}

bool Running(pid_t pid) { return pid > 0 && (kill(pid, 0) == 0 || errno == EPERM); }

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
  const std::string why = Probe(config_.dir);
  on_ = why.empty();
  if (!on_) {
    problem_ = "--cache-dir " + config_.dir + ": " + why;
    spdlog::error("{}: the disk tier is off (and FFTW's wisdom is not kept)", problem_);
    return;
  }
  std::lock_guard lock(mu_);
  Sweep();
}

std::string DiskTier::PathFor(const std::string& hash) const {
  return (fs::path(config_.dir) / hash.substr(0, 2) / (hash + ".wdf")).string();
}

bool DiskTier::Holds(const std::string& hash) const {
  std::error_code ec;
  return on_ && fs::exists(PathFor(hash), ec);
}

std::optional<std::string> DiskTier::Read(const std::string& hash) {
  if (!on_) return std::nullopt;
  const std::string path = PathFor(hash);
  std::error_code ec;
  if (config_.ttl_seconds > 0) {
    const auto written = fs::last_write_time(path, ec);
    if (ec) return std::nullopt;
    if (fs::file_time_type::clock::now() - written > std::chrono::seconds(config_.ttl_seconds)) {
      Remove(hash);
      std::lock_guard lock(mu_);
      ++evictions_;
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
  const std::string tmp =
      path + kTmp + std::to_string(getpid()) + "." + std::to_string(std::random_device{}());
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
  fs::rename(tmp, path, ec);  // atomic: readers see the old file or the whole new one
  if (ec) {
    spdlog::warn("cannot rename cache file into {}: {}", path, ec.message());
    fs::remove(tmp, ec);
    return;
  }
  std::lock_guard lock(mu_);
  bytes_ += static_cast<std::int64_t>(entry.size());
  ++entries_;
  written_since_sweep_ += static_cast<std::int64_t>(entry.size());
  const bool over = config_.max_bytes > 0 &&
                    (bytes_ > config_.max_bytes || written_since_sweep_ > config_.max_bytes / 10);
  const bool due = config_.ttl_seconds > 0 && std::chrono::steady_clock::now() - last_sweep_ >
                                                  std::chrono::seconds(config_.ttl_seconds) / 10;
  if (over || due) Sweep();
}

void DiskTier::Remove(const std::string& hash) {
  std::error_code ec;
  if (on_) fs::remove(PathFor(hash), ec);
}

void DiskTier::Clear() {
  if (!on_) return;
  std::lock_guard lock(mu_);
  std::error_code ec;
  for (auto it = fs::directory_iterator(config_.dir, ec); !ec && it != fs::directory_iterator();
       it.increment(ec)) {
    fs::remove_all(it->path(), ec);
  }
  bytes_ = entries_ = written_since_sweep_ = 0;
}

DiskTier::Usage DiskTier::usage() const {
  Usage u;
  if (!on_) return u;
  std::error_code ec;
  for (auto it = fs::recursive_directory_iterator(config_.dir, ec);
       !ec && it != fs::recursive_directory_iterator(); it.increment(ec)) {
    if (it->is_regular_file(ec) && it->path().extension() == ".wdf") {
      ++u.entries;
      u.bytes += static_cast<std::int64_t>(it->file_size(ec));
    }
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
      const pid_t writer = WriterOf(name);
      if (writer != getpid() && (!Running(writer) || now - used > kStaleTemporary)) {
        if (fs::remove(it->path(), fe)) ++swept;
      }
      continue;
    }
    if (it->path().extension() != ".wdf") continue;
    if (config_.ttl_seconds > 0 && now - used > std::chrono::seconds(config_.ttl_seconds)) {
      if (fs::remove(it->path(), fe)) ++expired;
      continue;
    }
    files.push_back({it->path(), used, static_cast<std::int64_t>(it->file_size(fe))});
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
  swept_ += swept;
  evictions_ += expired + evicted;
  bytes_ = bytes;
  entries_ = static_cast<std::int64_t>(files.size()) - evicted;
  written_since_sweep_ = 0;
  last_sweep_ = std::chrono::steady_clock::now();
}

}  // namespace fringe::server
