#include "boxfile/atomic_output.hpp"

#include <gtest/gtest.h>
#include <sys/resource.h>
#include <unistd.h>

#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>

namespace windlog::boxfile {
namespace {

namespace fs = std::filesystem;

// A fresh directory under the system's temporary directory, removed at scope end.
class ScratchDir {
 public:
  ScratchDir() {
    static int n = 0;
    path_ = fs::temp_directory_path() /
            ("windlog-boxfile-atomic-" + std::to_string(::getpid()) + "-" + std::to_string(n++));
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~ScratchDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
  std::string file(const std::string& name) const { return (path_ / name).string(); }
  std::set<std::string> entries() const {
    std::set<std::string> out;
    for (const auto& e : fs::directory_iterator(path_)) out.insert(e.path().filename().string());
    return out;
  }

 private:
  fs::path path_;
};

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

void spit(const std::string& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary) << bytes;
}

TEST(AtomicOutput, TemporaryIsAHiddenSiblingWithPidAndCounter) {
  const std::string pid = std::to_string(::getpid());
  struct Case {
    std::string path, prefix;
  };
  const Case cases[] = {
      {"out/box.bts", "out/.box.bts.tmp-" + pid + "-"},
      {"box.bts", ".box.bts.tmp-" + pid + "-"},
      {"/a/b/c", "/a/b/.c.tmp-" + pid + "-"},
      {"dir/", ""},
      {"", ""},
  };
  for (const auto& c : cases) {
    const std::string t = temporary_sibling(c.path);
    if (c.prefix.empty()) {
      EXPECT_EQ(t, "") << c.path;
    } else {
      EXPECT_EQ(t.rfind(c.prefix, 0), 0u) << c.path << " -> " << t;
      EXPECT_GT(t.size(), c.prefix.size()) << c.path;
    }
  }
  EXPECT_NE(temporary_sibling("x"), temporary_sibling("x"));  // the counter moves on
}

TEST(AtomicOutput, CommittedWriteReplacesAnExistingFile) {
  ScratchDir dir;
  const std::string path = dir.file("box.bts");
  spit(path, "old content");
  {
    AtomicOutput out;
    auto file = out.create(path);
    ASSERT_TRUE(file) << file.error().message;
    ASSERT_TRUE((*file)->write("new "));
    ASSERT_TRUE((*file)->write(std::string(3 << 20, 'x')));  // larger than the buffer
    EXPECT_EQ(slurp(path), "old content");                   // untouched until commit
    EXPECT_EQ(dir.entries().size(), 2u);                     // the file and its temporary
    EXPECT_EQ(fs::path((*file)->temp_path()).parent_path(), fs::path(path).parent_path());
    auto done = out.commit();
    ASSERT_TRUE(done) << done.error().message;
    EXPECT_TRUE(out.committed());
  }
  EXPECT_EQ(slurp(path), "new " + std::string(3 << 20, 'x'));
  EXPECT_EQ(dir.entries(), std::set<std::string>{"box.bts"});
}

TEST(AtomicOutput, DurableCommitSyncsAndRenames) {
  ScratchDir dir;
  AtomicOptions options;
  options.durable = true;
  options.buffer_bytes = 4;  // every write larger than the buffer
  AtomicOutput out(options);
  for (const char* name : {"a.bin", "b.bin"}) {
    auto file = out.create(dir.file(name));
    ASSERT_TRUE(file) << file.error().message;
    ASSERT_TRUE((*file)->write(std::string("ab")));
    ASSERT_TRUE((*file)->write(std::string("cdefgh")));
  }
  auto done = out.commit();
  ASSERT_TRUE(done) << done.error().message;
  EXPECT_EQ(slurp(dir.file("a.bin")), "abcdefgh");
  EXPECT_EQ(slurp(dir.file("b.bin")), "abcdefgh");
  EXPECT_EQ(dir.entries(), (std::set<std::string>{"a.bin", "b.bin"}));
}

TEST(AtomicOutput, DestroyedWithoutCommitLeavesNothingAndKeepsTheOldFile) {
  ScratchDir dir;
  spit(dir.file("a.bin"), "keep me");
  {
    AtomicOutput out;
    for (const char* name : {"a.bin", "b.bin"}) {
      auto file = out.create(dir.file(name));
      ASSERT_TRUE(file) << file.error().message;
      ASSERT_TRUE((*file)->write("partial"));
    }
  }
  EXPECT_EQ(dir.entries(), std::set<std::string>{"a.bin"});
  EXPECT_EQ(slurp(dir.file("a.bin")), "keep me");
}

TEST(AtomicOutput, AFailedMemberLeavesNoneOfTheSet) {
  ScratchDir dir;
  spit(dir.file("plain"), "a regular file, not a directory");
  {
    AtomicOutput out;
    auto a = out.create(dir.file("a.bin"));
    ASSERT_TRUE(a);
    ASSERT_TRUE((*a)->write("aaaa"));
    auto b = out.create(dir.file("plain/b.bin"));
    ASSERT_FALSE(b);
    EXPECT_EQ(b.error().code, BoxFileErrc::kIo);
    EXPECT_NE(b.error().message.find(dir.file("plain/b.bin")), std::string::npos)
        << b.error().message;
    EXPECT_NE(b.error().message.find("Not a directory"), std::string::npos) << b.error().message;
  }
  EXPECT_EQ(dir.entries(), std::set<std::string>{"plain"});
}

TEST(AtomicOutput, CommitOverADirectoryFailsBeforeAnyRename) {
  ScratchDir dir;
  fs::create_directory(dir.file("b.bin"));
  AtomicOutput out;
  for (const char* name : {"a.bin", "b.bin"}) {
    auto file = out.create(dir.file(name));
    ASSERT_TRUE(file) << file.error().message;
    ASSERT_TRUE((*file)->write("data"));
  }
  auto done = out.commit();
  ASSERT_FALSE(done);
  EXPECT_EQ(done.error().code, BoxFileErrc::kIo);
  EXPECT_NE(done.error().message.find("Is a directory"), std::string::npos) << done.error().message;
  EXPECT_EQ(dir.entries(), std::set<std::string>{"b.bin"});  // no a.bin, no temporaries
  EXPECT_FALSE(out.commit());                                // abandoned: refuses again
  EXPECT_FALSE(out.create(dir.file("c.bin")));
}

TEST(AtomicOutput, RefusesTheSamePathTwiceAndANameless) {
  ScratchDir dir;
  AtomicOutput out;
  ASSERT_TRUE(out.create(dir.file("a")));
  auto again = out.create(dir.file("a"));
  ASSERT_FALSE(again);
  EXPECT_EQ(again.error().code, BoxFileErrc::kInvalidArgument);
  auto nameless = out.create(dir.file("sub/"));
  ASSERT_FALSE(nameless);
  EXPECT_EQ(nameless.error().code, BoxFileErrc::kInvalidArgument);
}

// The child of the death test below: 0 if the refused write is reported with its cause and
// nothing is left in the directory.
int write_past_the_size_limit(const ScratchDir& dir) {
  std::signal(SIGXFSZ, SIG_IGN);
  const rlimit limit{64 << 10, 64 << 10};
  ::setrlimit(RLIMIT_FSIZE, &limit);
  AtomicOutput out;
  auto file = out.create(dir.file("big.bin"));
  if (!file) return 2;
  auto written = (*file)->write(std::string(std::size_t{1} << 20, 'x'));
  auto done = written ? out.commit() : written;
  const bool said_why = !done && done.error().message.find("File too large") != std::string::npos;
  return said_why && dir.entries().empty() ? 0 : 1;
}

// A write the OS refuses half way (the file size limit: EFBIG, which root gets too) leaves
// nothing behind. In a forked child (the default "fast" death-test style), so that the limit
// does not reach the other tests and the parent sees the same directory.
TEST(AtomicOutputDeathTest, AWriteRefusedByTheOsLeavesNothing) {
  ScratchDir dir;
  EXPECT_EXIT(std::_Exit(write_past_the_size_limit(dir)), ::testing::ExitedWithCode(0), "");
  EXPECT_TRUE(dir.entries().empty());
}

TEST(AtomicOutput, WriteFileAtomically) {
  ScratchDir dir;
  ASSERT_TRUE(write_file_atomically(dir.file("t.json"), "{}\n"));
  EXPECT_EQ(slurp(dir.file("t.json")), "{}\n");
  auto missing = write_file_atomically(dir.file("no/such/dir/t.json"), "{}");
  ASSERT_FALSE(missing);
  EXPECT_NE(missing.error().message.find("No such file or directory"), std::string::npos);
  EXPECT_EQ(dir.entries(), std::set<std::string>{"t.json"});
}

TEST(AtomicDirectory, BuildsUnderATemporaryNameAndRenamesIntoPlace) {
  ScratchDir dir;
  const std::string path = dir.file("tex");
  {
    auto d = AtomicDirectory::create(path);
    ASSERT_TRUE(d) << d.error().message;
    spit(d->file("frame.png"), "png");
    EXPECT_FALSE(fs::exists(path));
    EXPECT_EQ(fs::path(d->temp_path()).parent_path(), fs::path(path).parent_path());
    ASSERT_TRUE(d->commit());
  }
  EXPECT_EQ(slurp(dir.file("tex/frame.png")), "png");
  EXPECT_EQ(dir.entries(), std::set<std::string>{"tex"});
}

TEST(AtomicDirectory, AbandonedRemovesEverything) {
  ScratchDir dir;
  {
    auto d = AtomicDirectory::create(dir.file("tex"));
    ASSERT_TRUE(d);
    spit(d->file("frame.png"), "png");
    AtomicDirectory moved = std::move(*d);  // ownership moves; one removal
  }
  EXPECT_TRUE(dir.entries().empty());
}

TEST(AtomicDirectory, RefusesAnExistingPathAndAnUnusableParent) {
  ScratchDir dir;
  fs::create_directory(dir.file("tex"));
  spit(dir.file("plain"), "x");
  struct Case {
    std::string path;
    BoxFileErrc code;
    std::string cause;
  };
  const Case cases[] = {
      {dir.file("tex"), BoxFileErrc::kExists, "already exists"},
      {dir.file("plain"), BoxFileErrc::kExists, "already exists"},
      {dir.file("plain/tex"), BoxFileErrc::kIo, "Not a directory"},
      {dir.file("missing/tex"), BoxFileErrc::kIo, "No such file or directory"},
  };
  for (const auto& c : cases) {
    auto d = AtomicDirectory::create(c.path);
    ASSERT_FALSE(d) << c.path;
    EXPECT_EQ(d.error().code, c.code) << c.path;
    EXPECT_NE(d.error().message.find(c.path), std::string::npos) << d.error().message;
    EXPECT_NE(d.error().message.find(c.cause), std::string::npos) << d.error().message;
  }
  EXPECT_EQ(dir.entries(), (std::set<std::string>{"tex", "plain"}));
}

TEST(AtomicDirectory, CommitDoesNotReplaceADirectoryThatAppeared) {
  ScratchDir dir;
  auto d = AtomicDirectory::create(dir.file("tex"));
  ASSERT_TRUE(d);
  spit(d->file("frame.png"), "png");
  fs::create_directory(dir.file("tex"));  // someone else's, empty
  auto done = d->commit();
  ASSERT_FALSE(done);
  EXPECT_EQ(done.error().code, BoxFileErrc::kExists);
  EXPECT_TRUE(fs::is_empty(dir.file("tex")));
  EXPECT_EQ(dir.entries(), std::set<std::string>{"tex"});
}

}  // namespace
}  // namespace windlog::boxfile
