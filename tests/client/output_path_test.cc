// The CLI's received files (issue 21): written chunk by chunk to a
// temporary file, renamed over the target only when whole and committed;
// any chunk out of order, of another size or name, past its size or over
// the bound is refused (DATA_LOSS) and leaves what was there.
#include "output_path.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

namespace fringe {
namespace {

namespace fs = std::filesystem;

class ReceivedFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("fringe-received-" + std::to_string(getpid()));
    fs::create_directories(dir_);
    target_ = (dir_ / "out.exr").string();
    std::ofstream(target_) << "before";
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string Read() const {
    std::ifstream in(target_);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  }
  int Entries() const {
    return static_cast<int>(std::distance(fs::directory_iterator(dir_), fs::directory_iterator()));
  }
  fs::path dir_;
  std::string target_;
};

TEST_F(ReceivedFileTest, AWholeFileReplacesTheTargetOnlyWhenCommitted) {
  {
    ReceivedFile f(target_);
    ASSERT_TRUE(f.Add(0, "hello ", false, 11, "").ok());
    EXPECT_EQ(Read(), "before");  // not yet
    ASSERT_TRUE(f.Add(6, "world", true, 11, "").ok());
    EXPECT_TRUE(f.whole());
    EXPECT_EQ(Read(), "before");
    ASSERT_TRUE(f.Commit().ok());
  }
  EXPECT_EQ(Read(), "hello world");
  EXPECT_EQ(Entries(), 1);  // no temporary left
  EXPECT_TRUE(WriteFileAtomically(target_, "").ok());  // an empty file is a file
  EXPECT_EQ(Read(), "");
}

TEST_F(ReceivedFileTest, BadChunksAreRefusedAndLeaveWhatWasThere) {
  const auto refused = [&](auto&& feed, const std::string& words) {
    {
      ReceivedFile f(target_, "plane-0001.png");
      const Status s = feed(f);
      EXPECT_EQ(s.code(), StatusCode::kDataLoss) << words;
      EXPECT_NE(s.message().find(words), std::string::npos) << s.message();
      EXPECT_FALSE(f.Commit().ok());
    }
    EXPECT_EQ(Read(), "before") << words;
    EXPECT_EQ(Entries(), 1) << words;  // its temporary removed
  };
  const std::string name = "plane-0001.png";
  refused([&](ReceivedFile& f) { return f.Add(0, "abc", true, 3, "../../etc/x"); },
          "named '../../etc/x' where 'plane-0001.png' was expected");
  refused([&](ReceivedFile& f) { return f.Add(0, "abc", true, 5, name); },
          "chunks that do not end at its size (3 of 5 bytes)");
  refused([&](ReceivedFile& f) { return f.Add(0, "abc", false, 1LL << 40, name); },
          "over the 1088 MiB a file may have");
  refused(
      [&](ReceivedFile& f) {
        EXPECT_TRUE(f.Add(0, "ab", false, 4, name).ok());
        return f.Add(3, "c", true, 4, name);
      },
      "a chunk out of order");
  refused(
      [&](ReceivedFile& f) {
        EXPECT_TRUE(f.Add(0, "ab", false, 4, name).ok());
        return f.Add(2, "cd", true, 5, name);
      },
      "its size changed between chunks");
  refused(
      [&](ReceivedFile& f) {
        EXPECT_TRUE(f.Add(0, "ab", true, 2, name).ok());
        return f.Add(2, "cd", true, 2, name);
      },
      "a chunk after its last");
  // Not whole: FAILED_PRECONDITION at commit, the target as it was.
  {
    ReceivedFile f(target_);
    ASSERT_TRUE(f.Add(0, "ab", false, 4, "").ok());
    EXPECT_EQ(f.Commit().code(), StatusCode::kFailedPrecondition);
  }
  EXPECT_EQ(Read(), "before");
  EXPECT_EQ(Entries(), 1);
}

}  // namespace
}  // namespace fringe
