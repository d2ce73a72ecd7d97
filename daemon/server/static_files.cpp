#include "daemon/server/static_files.hpp"

#include <system_error>
#include <vector>

#include "daemon/server/url.hpp"

namespace windlog::daemon::server {

namespace fs = std::filesystem;

StaticFiles::StaticFiles(fs::path root) : root_(std::move(root)) {}

std::string_view content_type_for(const fs::path& path) {
  struct Mime {
    std::string_view ext, type;
  };
  static constexpr Mime kTypes[] = {
      {".html", "text/html; charset=utf-8"},
      {".htm", "text/html; charset=utf-8"},
      {".js", "text/javascript; charset=utf-8"},
      {".mjs", "text/javascript; charset=utf-8"},
      {".css", "text/css; charset=utf-8"},
      {".json", "application/json"},
      {".map", "application/json"},
      {".svg", "image/svg+xml"},
      {".png", "image/png"},
      {".jpg", "image/jpeg"},
      {".jpeg", "image/jpeg"},
      {".ico", "image/x-icon"},
      {".wasm", "application/wasm"},
      {".txt", "text/plain; charset=utf-8"},
      {".md", "text/plain; charset=utf-8"},
      {".glsl", "text/plain; charset=utf-8"},
  };
  const std::string ext = path.extension().string();
  for (const auto& m : kTypes) {
    if (m.ext == ext) return m.type;
  }
  return "application/octet-stream";
}

Expected<StaticFile, StaticError> StaticFiles::resolve(std::string_view url_path) const {
  if (url_path.empty() || url_path.front() != '/') return unexpected(StaticError::kBadRequest);
  const auto decoded = percent_decode(url_path);
  if (!decoded || decoded->find('\\') != std::string::npos) {
    return unexpected(StaticError::kBadRequest);
  }
  // Walk the segments ourselves: ".." is refused outright (never normalised away), so
  // "/a/../../etc/passwd" cannot be made to look inside.
  fs::path relative;
  std::string_view rest = *decoded;
  bool trailing_slash = rest.back() == '/';
  while (!rest.empty()) {
    const auto slash = rest.find('/');
    const std::string_view seg = rest.substr(0, slash);
    rest = slash == std::string_view::npos ? std::string_view{} : rest.substr(slash + 1);
    if (seg.empty() || seg == ".") continue;
    if (seg == "..") return unexpected(StaticError::kForbidden);
    if (seg.front() == '.') return unexpected(StaticError::kNotFound);  // .git, .env, ...
    relative /= std::string(seg);
  }
  if (relative.empty() || trailing_slash) relative /= "index.html";

  std::error_code ec;
  const fs::path root = fs::canonical(root_, ec);
  if (ec) return unexpected(StaticError::kNotFound);
  const fs::path real = fs::canonical(root / relative, ec);
  if (ec) return unexpected(StaticError::kNotFound);
  // Inside the root means: the root's components are a prefix of the file's.
  auto r = root.begin();
  auto p = real.begin();
  for (; r != root.end(); ++r, ++p) {
    if (p == real.end() || *p != *r) return unexpected(StaticError::kForbidden);
  }
  if (!fs::is_regular_file(real, ec)) return unexpected(StaticError::kNotFound);
  const auto size = fs::file_size(real, ec);
  if (ec) return unexpected(StaticError::kNotFound);
  return StaticFile{real, std::string(content_type_for(real)), size};
}

}  // namespace windlog::daemon::server
