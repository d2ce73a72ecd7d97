#include "daemon/server/static_files.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <fstream>

namespace windlog::daemon::server {
namespace {

namespace fs = std::filesystem;

class StaticFilesTest : public ::testing::Test {
 protected:
  void SetUp() override {
    char tmpl[] = "/tmp/windlog-static-XXXXXX";
    ASSERT_NE(::mkdtemp(tmpl), nullptr);
    base_ = tmpl;
    root_ = base_ / "web";
    fs::create_directories(root_ / "js");
    write(root_ / "index.html", "<html>");
    write(root_ / "js" / "app.js", "let x;");
    write(root_ / "js" / "index.html", "js index");
    write(root_ / ".secret", "hidden");
    write(base_ / "outside.txt", "private");
    fs::create_symlink(base_ / "outside.txt", root_ / "escape.txt");
    fs::create_symlink(base_, root_ / "up");
    fs::create_symlink(root_ / "js" / "app.js", root_ / "inside.js");
  }
  void TearDown() override { fs::remove_all(base_); }
  static void write(const fs::path& p, const std::string& text) { std::ofstream(p) << text; }

  fs::path base_, root_;
};

TEST_F(StaticFilesTest, ServesFilesAndIndexes) {
  StaticFiles files(root_);
  auto index = files.resolve("/");
  ASSERT_TRUE(index);
  EXPECT_EQ(index->path.filename(), "index.html");
  EXPECT_EQ(index->content_type, "text/html; charset=utf-8");
  auto js = files.resolve("/js/app.js");
  ASSERT_TRUE(js);
  EXPECT_EQ(js->size_bytes, 6u);
  EXPECT_EQ(js->content_type, "text/javascript; charset=utf-8");
  EXPECT_EQ(files.resolve("/js/")->path, fs::canonical(root_ / "js" / "index.html"));
  EXPECT_EQ(files.resolve("/js/%61pp.js")->path, js->path);  // %61 = 'a'
}

TEST_F(StaticFilesTest, SymlinkInsideTheRootIsFine) {
  StaticFiles files(root_);
  auto link = files.resolve("/inside.js");
  ASSERT_TRUE(link);
  EXPECT_EQ(link->path, fs::canonical(root_ / "js" / "app.js"));
}

TEST_F(StaticFilesTest, RefusesTraversalAndEscapes) {
  StaticFiles files(root_);
  struct Case {
    const char* path;
    StaticError expected;
  };
  const Case cases[] = {
      {"/../outside.txt", StaticError::kForbidden},
      {"/js/../../outside.txt", StaticError::kForbidden},
      {"/%2e%2e/outside.txt", StaticError::kForbidden},
      {"/js/%2E%2E/%2E%2E/outside.txt", StaticError::kForbidden},
      {"/escape.txt", StaticError::kForbidden},      // symlink to a file outside
      {"/up/outside.txt", StaticError::kForbidden},  // symlinked directory outside
      {"/..%5coutside.txt", StaticError::kBadRequest},
      {"/a%00b", StaticError::kBadRequest},
      {"/bad%zz", StaticError::kBadRequest},
      {"relative", StaticError::kBadRequest},
      {"/.secret", StaticError::kNotFound},
      {"/missing.html", StaticError::kNotFound},
  };
  for (const auto& c : cases) {
    auto r = files.resolve(c.path);
    ASSERT_FALSE(r) << c.path;
    EXPECT_EQ(r.error(), c.expected) << c.path;
  }
}

TEST_F(StaticFilesTest, MissingRootServesNothing) {
  StaticFiles files(base_ / "nope");
  EXPECT_EQ(files.resolve("/").error(), StaticError::kNotFound);
}

}  // namespace
}  // namespace windlog::daemon::server
