#pragma once
// Maps URL paths to files under the web root, refusing everything that could leave it: "..",
// percent-encoded tricks, backslashes, NUL bytes, dot-files, and symlinks whose target is outside
// the root (checked on the canonical path, so a link anywhere in the chain is caught). No Beast
// here: the HTTP session serves what resolve() returns.

#include <filesystem>
#include <string>
#include <string_view>

#include "common/expected.hpp"

namespace windlog::daemon::server {

enum class StaticError {
  kBadRequest,  // malformed escape, NUL, backslash, not starting with '/'
  kForbidden,   // traversal ("..") or a symlink escaping the root
  kNotFound,    // no such regular file (or a dot-file, or the root is missing)
};

struct StaticFile {
  std::filesystem::path path;  // canonical, inside the root
  std::string content_type;
  std::uintmax_t size_bytes = 0;
};

class StaticFiles {
 public:
  // The root need not exist yet (the web assets may be installed later); resolve() then says
  // kNotFound until it does.
  explicit StaticFiles(std::filesystem::path root);

  // url_path: the request target's path, still percent-encoded ("/", "/js/app.js"). A path
  // ending in '/' serves its index.html.
  Expected<StaticFile, StaticError> resolve(std::string_view url_path) const;

  const std::filesystem::path& root() const { return root_; }

 private:
  std::filesystem::path root_;
};

// By extension; "application/octet-stream" when unknown.
std::string_view content_type_for(const std::filesystem::path& path);

}  // namespace windlog::daemon::server
