// The WDF cache's disk tier: a folder that cannot be written turns the tier
// off and says why (the cache still computes and serves); temporaries of
// killed writers are swept at start; the folder is held within its bytes
// (least recently used first) and its TTL.
#include "disk_tier.h"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "wdf_cache.h"

namespace fringe {
namespace {

namespace fs = std::filesystem;

struct TempFolder {
  fs::path path;
  explicit TempFolder(const std::string& name)
      : path(fs::temp_directory_path() / (name + "-" + std::to_string(getpid()))) {
    fs::remove_all(path);
  }
  ~TempFolder() {
    std::error_code ec;
    fs::permissions(path, fs::perms::owner_all, fs::perm_options::add, ec);
    fs::remove_all(path, ec);
  }
};

void Touch(const fs::path& p, const std::string& content, fs::file_time_type when) {
  fs::create_directories(p.parent_path());
  std::ofstream(p, std::ios::binary) << content;
  fs::last_write_time(p, when);
}

// A pid that ran and has exited (its zombie reaped): no process has it.
pid_t DeadPid() {
  const pid_t child = fork();
  if (child == 0) _exit(0);
  int status = 0;
  waitpid(child, &status, 0);
  return child;
}

TEST(DiskTier, AFolderThatCannotBeWrittenTurnsTheTierOffAndSaysWhy) {
  TempFolder tmp("fringe-disk-off");
  fs::create_directories(tmp.path);
  std::ofstream(tmp.path / "a-file") << "x";
  for (const std::string& dir :
       {std::string("/proc/nope"), (tmp.path / "a-file" / "cache").string()}) {
    server::DiskTier disk({.dir = dir});
    EXPECT_TRUE(disk.configured());
    EXPECT_FALSE(disk.on()) << dir;
    EXPECT_FALSE(disk.problem().empty()) << dir;
    EXPECT_FALSE(disk.Holds("ab12"));
    EXPECT_FALSE(disk.Read("ab12").has_value());
    disk.Write("ab12", "entry");  // nothing, and no crash
  }
  if (geteuid() != 0) {  // root writes anywhere: the permission case needs a user
    const fs::path ro = tmp.path / "read-only";
    fs::create_directories(ro);
    fs::permissions(ro, fs::perms::owner_read | fs::perms::owner_exec);
    server::DiskTier disk({.dir = ro.string()});
    EXPECT_FALSE(disk.on());
    EXPECT_NE(disk.problem().find("cannot write"), std::string::npos) << disk.problem();
  }
  // The cache computes and serves without it, and its stats say why.
  server::WdfCache cache(server::CacheConfig{.disk = {.dir = "/proc/nope"}});
  int computed = 0;
  auto compute = [&]() -> StatusOr<PreparedWdfStore::Computed> {
    ++computed;
    return PreparedWdfStore::Computed{std::make_shared<const int>(7), 64};
  };
  const PreparedWdfStore::ObjectCodec codec{
      [](const void* o) { return std::to_string(*static_cast<const int*>(o)); },
      [](std::string_view b) -> StatusOr<PreparedWdfStore::Computed> {
        return PreparedWdfStore::Computed{std::make_shared<const int>(std::stoi(std::string(b))),
                                          64};
      }};
  ASSERT_TRUE(cache.GetOrComputeObject("test/a", compute, &codec).ok());
  auto again = cache.GetOrComputeObject("test/a", compute, &codec);
  ASSERT_TRUE(again.ok());
  EXPECT_EQ(again->tier, StoreTier::kMemory);
  EXPECT_EQ(computed, 1);
  const server::CacheStatsSnapshot stats = cache.Stats();
  ASSERT_EQ(stats.tiers.size(), 2u);
  EXPECT_EQ(stats.tiers[1].name, "disk");
  EXPECT_FALSE(stats.tiers[1].available);
  EXPECT_NE(stats.tiers[1].problem.find("/proc/nope"), std::string::npos) << stats.tiers[1].problem;
  EXPECT_EQ(stats.tiers[1].misses, 0);  // an off tier is not asked
}

// Temporaries are named "<hash>.wdf.tmp.<pid>.<nonce>.<seq>.<host>".
TEST(DiskTier, TheStartSweepsTemporariesOfWritersThatStopped) {
  TempFolder tmp("fringe-disk-sweep");
  char name[256] = {0};
  gethostname(name, sizeof name - 1);
  const std::string host = name;
  const std::string me = std::to_string(getpid());
  const auto now = fs::file_time_type::clock::now();
  const auto temporary = [&](const std::string& dir, const std::string& writer) {
    return tmp.path / dir / (dir + "1.wdf.tmp." + writer);
  };
  // A writer of this host that has exited; an earlier process that had
  // this pid (a container's pid 1 after a restart); one that runs, fresh
  // and over an hour old; another host's, whose pids mean nothing here.
  const fs::path dead = temporary("ab", std::to_string(DeadPid()) + ".5.0." + host);
  const fs::path earlier = temporary("ac", me + ".not-this-process.0." + host);
  const fs::path live = temporary("cd", "1.5.0." + host);
  const fs::path live_old = temporary("ce", "1.5.1." + host);
  const fs::path elsewhere = temporary("cf", std::to_string(DeadPid()) + ".5.0.other.host");
  const fs::path entry = tmp.path / "cd" / "cd3.wdf";
  for (const fs::path& p : {dead, earlier, live, elsewhere, entry}) Touch(p, "x", now);
  Touch(live_old, "x", now - std::chrono::hours(2));
  server::DiskTier disk({.dir = tmp.path.string()});
  ASSERT_TRUE(disk.on()) << disk.problem();
  EXPECT_FALSE(fs::exists(dead));
  EXPECT_FALSE(fs::exists(earlier));
  EXPECT_TRUE(fs::exists(live));
  EXPECT_FALSE(fs::exists(live_old));
  EXPECT_TRUE(fs::exists(elsewhere));
  EXPECT_TRUE(fs::exists(entry));
  EXPECT_EQ(disk.usage().swept, 3);
  EXPECT_EQ(disk.usage().entries, 1);
  EXPECT_EQ(disk.Read("cd3"), "x");
  // This process's own writes leave no temporary behind.
  disk.Write("ee01", "entry");
  std::size_t files = 0;
  for (const auto& f : fs::directory_iterator(tmp.path / "ee")) files += f.is_regular_file();
  EXPECT_EQ(files, 1u);
}

TEST(DiskTier, TheFolderStaysWithinItsBytesLeastRecentlyUsedFirst) {
  TempFolder tmp("fringe-disk-bound");
  server::DiskTier disk({.dir = tmp.path.string(), .max_bytes = 2500});
  ASSERT_TRUE(disk.on()) << disk.problem();
  const std::string kilobyte(1000, 'x');
  disk.Write("aa01", kilobyte);
  disk.Write("bb02", kilobyte);
  // Their times apart (file times can be coarse), then a's use makes b the oldest.
  const auto now = fs::file_time_type::clock::now();
  fs::last_write_time(disk.PathFor("aa01"), now - std::chrono::seconds(20));
  fs::last_write_time(disk.PathFor("bb02"), now - std::chrono::seconds(10));
  EXPECT_EQ(disk.Read("aa01"), kilobyte);
  disk.Write("cc03", kilobyte);
  EXPECT_TRUE(disk.Holds("aa01"));
  EXPECT_FALSE(disk.Holds("bb02"));
  EXPECT_TRUE(disk.Holds("cc03"));
  const server::DiskTier::Usage u = disk.usage();
  EXPECT_EQ(u.entries, 2);
  EXPECT_LE(u.bytes, 2500);
  EXPECT_EQ(u.evictions, 1);
  // An entry over the whole bound is not written at all.
  disk.Write("dd04", std::string(3000, 'y'));
  EXPECT_FALSE(disk.Holds("dd04"));
  EXPECT_TRUE(disk.Holds("aa01"));
}

TEST(DiskTier, EntriesUnusedForTheTtlAreRemovedAtStartAndOnRead) {
  TempFolder tmp("fringe-disk-ttl");
  const auto now = fs::file_time_type::clock::now();
  {
    server::DiskTier disk({.dir = tmp.path.string(), .ttl_seconds = 3600});
    ASSERT_TRUE(disk.on());
    disk.Write("aa01", "old");
    disk.Write("bb02", "fresh");
    fs::last_write_time(disk.PathFor("aa01"), now - std::chrono::hours(2));
    EXPECT_FALSE(disk.Holds("aa01"));             // expired: not held
    EXPECT_FALSE(disk.Read("aa01").has_value());  // a miss, and removed
    EXPECT_FALSE(fs::exists(disk.PathFor("aa01")));
    EXPECT_EQ(disk.Read("bb02"), "fresh");
    EXPECT_EQ(disk.usage().evictions, 1);
    disk.Write("cc03", "idle");
    fs::last_write_time(disk.PathFor("cc03"), now - std::chrono::hours(3));
  }
  server::DiskTier restarted({.dir = tmp.path.string(), .ttl_seconds = 3600});
  EXPECT_FALSE(fs::exists(restarted.PathFor("cc03")));
  EXPECT_TRUE(restarted.Holds("bb02"));
  EXPECT_EQ(restarted.usage().evictions, 1);
  // Without a TTL nothing expires.
  Touch(restarted.PathFor("dd04"), "ancient", now - std::chrono::hours(24 * 400));
  server::DiskTier forever({.dir = tmp.path.string()});
  EXPECT_EQ(forever.Read("dd04"), "ancient");
}

}  // namespace
}  // namespace fringe
