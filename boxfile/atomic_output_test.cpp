#include "boxfile/atomic_output.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <set>
#include <string>

#include "boxfile/test_support.hpp"

namespace windlog::boxfile {
namespace {

namespace fs = std::filesystem;
using testing::limit_file_size;
using testing::read_bytes;
using testing::ScratchDir;
using testing::write_bytes;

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
  ScratchDir dir("atomic");
  const std::string path = dir.file("box.bts");
  write_bytes(path, "old content");
  {
    AtomicOutput out;
    auto file = out.create(path);
    ASSERT_TRUE(file) << file.error().message;
    ASSERT_TRUE((*file)->write("new "));
    ASSERT_TRUE((*file)->write(std::string(3 << 20, 'x')));  // larger than the buffer
    EXPECT_EQ(read_bytes(path), "old content");              // untouched until commit
    EXPECT_EQ(dir.entries().size(), 2u);                     // the file and its temporary
    EXPECT_EQ(fs::path((*file)->temp_path()).parent_path(), fs::path(path).parent_path());
    auto done = out.commit();
    ASSERT_TRUE(done) << done.error().message;
    EXPECT_TRUE(out.committed());
  }
  EXPECT_EQ(read_bytes(path), "new " + std::string(3 << 20, 'x'));
  EXPECT_EQ(dir.entries(), std::set<std::string>{"box.bts"});
}

TEST(AtomicOutput, DurableCommitSyncsAndRenames) {
  ScratchDir dir("atomic");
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
  EXPECT_EQ(read_bytes(dir.file("a.bin")), "abcdefgh");
  EXPECT_EQ(read_bytes(dir.file("b.bin")), "abcdefgh");
  EXPECT_EQ(dir.entries(), (std::set<std::string>{"a.bin", "b.bin"}));
}

TEST(AtomicOutput, DestroyedWithoutCommitLeavesNothingAndKeepsTheOldFile) {
  ScratchDir dir("atomic");
  write_bytes(dir.file("a.bin"), "keep me");
  {
    AtomicOutput out;
    for (const char* name : {"a.bin", "b.bin"}) {
      auto file = out.create(dir.file(name));
      ASSERT_TRUE(file) << file.error().message;
      ASSERT_TRUE((*file)->write("partial"));
    }
  }
  EXPECT_EQ(dir.entries(), std::set<std::string>{"a.bin"});
  EXPECT_EQ(read_bytes(dir.file("a.bin")), "keep me");
}

TEST(AtomicOutput, AFailedMemberLeavesNoneOfTheSet) {
  ScratchDir dir("atomic");
  write_bytes(dir.file("plain"), "a regular file, not a directory");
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
  ScratchDir dir("atomic");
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
  ScratchDir dir("atomic");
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
  limit_file_size(64 << 10);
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
  ScratchDir dir("atomic");
  EXPECT_EXIT(std::_Exit(write_past_the_size_limit(dir)), ::testing::ExitedWithCode(0), "");
  EXPECT_TRUE(dir.entries().empty());
}

TEST(AtomicOutput, WriteFileAtomically) {
  ScratchDir dir("atomic");
  ASSERT_TRUE(write_file_atomically(dir.file("t.json"), "{}\n"));
  EXPECT_EQ(read_bytes(dir.file("t.json")), "{}\n");
  auto missing = write_file_atomically(dir.file("no/such/dir/t.json"), "{}");
  ASSERT_FALSE(missing);
  EXPECT_NE(missing.error().message.find("No such file or directory"), std::string::npos);
  EXPECT_EQ(dir.entries(), std::set<std::string>{"t.json"});
}

TEST(AtomicDirectory, BuildsUnderATemporaryNameAndRenamesIntoPlace) {
  ScratchDir dir("atomic");
  const std::string path = dir.file("tex");
  {
    auto d = AtomicDirectory::create(path);
    ASSERT_TRUE(d) << d.error().message;
    write_bytes(d->file("frame.png"), "png");
    EXPECT_FALSE(fs::exists(path));
    EXPECT_EQ(fs::path(d->temp_path()).parent_path(), fs::path(path).parent_path());
    ASSERT_TRUE(d->commit());
  }
  EXPECT_EQ(read_bytes(dir.file("tex/frame.png")), "png");
  EXPECT_EQ(dir.entries(), std::set<std::string>{"tex"});
}

TEST(AtomicDirectory, AbandonedRemovesEverything) {
  ScratchDir dir("atomic");
  {
    auto d = AtomicDirectory::create(dir.file("tex"));
    ASSERT_TRUE(d);
    write_bytes(d->file("frame.png"), "png");
    AtomicDirectory moved = std::move(*d);  // ownership moves; one removal
  }
  EXPECT_TRUE(dir.entries().empty());
}

TEST(AtomicDirectory, RefusesAnExistingPathAndAnUnusableParent) {
  ScratchDir dir("atomic");
  fs::create_directory(dir.file("tex"));
  write_bytes(dir.file("plain"), "x");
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
  ScratchDir dir("atomic");
  auto d = AtomicDirectory::create(dir.file("tex"));
  ASSERT_TRUE(d);
  write_bytes(d->file("frame.png"), "png");
  fs::create_directory(dir.file("tex"));  // someone else's, empty
  auto done = d->commit();
  ASSERT_FALSE(done);
  EXPECT_EQ(done.error().code, BoxFileErrc::kExists);
  EXPECT_TRUE(fs::is_empty(dir.file("tex")));
  EXPECT_EQ(dir.entries(), std::set<std::string>{"tex"});
}

}  // namespace
}  // namespace windlog::boxfile
