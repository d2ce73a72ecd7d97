#include "boxfile/atomic_output.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <system_error>

namespace windlog::boxfile {
namespace {

namespace fs = std::filesystem;

std::atomic<unsigned long> temp_counter{0};

// Writes all of [data, data + n) to fd; 0 or errno.
int write_all(int fd, const char* data, std::size_t n) {
  while (n > 0) {
    const ssize_t k = ::write(fd, data, n);
    if (k < 0) {
      if (errno == EINTR) continue;
      return errno;
    }
    data += k;
    n -= static_cast<std::size_t>(k);
  }
  return 0;
}

// fsync of a directory, so that a rename in it is durable.
int sync_directory(const std::string& dir) {
  const int fd = ::open(dir.empty() ? "." : dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return errno;
  const int rc = ::fsync(fd) == 0 ? 0 : errno;
  ::close(fd);
  return rc;
}

std::string parent_of(const std::string& path) {
  return fs::path(path).parent_path().string();
}

}  // namespace

Unexpected<BoxFileError> io_error(std::string_view path, std::string_view what, int errnum) {
  std::string message(path);
  message += ": ";
  message += what;
  message += ": ";
  message += std::strerror(errnum);
  return boxfile_error(BoxFileErrc::kIo, std::move(message));
}

std::string temporary_sibling(const std::string& path) {
  const fs::path p(path);
  const std::string name = p.filename().string();
  if (name.empty() || name == "." || name == "..") return {};
  const std::string temp = "." + name + ".tmp-" + std::to_string(::getpid()) + "-" +
                           std::to_string(temp_counter.fetch_add(1));
  return (p.parent_path() / temp).string();
}

// --- AtomicFile ------------------------------------------------------------------------------

AtomicFile::AtomicFile(std::string path, std::string temp_path, int fd, std::size_t buffer_bytes)
    : path_(std::move(path)), temp_path_(std::move(temp_path)), fd_(fd), buffer_(buffer_bytes) {}

AtomicFile::~AtomicFile() {
  if (fd_ >= 0) ::close(fd_);
}

BoxFileResult<void> AtomicFile::write(const void* data, std::size_t n) {
  if (failed_ || fd_ < 0)
    return boxfile_error(BoxFileErrc::kIo, path_ + ": write after a failed or closed write");
  const char* p = static_cast<const char*>(data);
  bytes_ += n;
  if (used_ + n <= buffer_.size()) {
    if (n > 0) std::memcpy(buffer_.data() + used_, p, n);
    used_ += n;
    return {};
  }
  WINDLOG_TRY(flush());
  if (n >= buffer_.size()) {
    // Large blocks (a box's time block) go straight to the kernel: copying them first costs.
    if (const int err = write_all(fd_, p, n)) {
      failed_ = true;
      return io_error(path_, "cannot write (temporary " + temp_path_ + ")", err);
    }
    return {};
  }
  std::memcpy(buffer_.data(), p, n);
  used_ = n;
  return {};
}

BoxFileResult<void> AtomicFile::flush() {
  if (used_ == 0) return {};
  const int err = write_all(fd_, buffer_.data(), used_);
  used_ = 0;
  if (err) {
    failed_ = true;
    return io_error(path_, "cannot write (temporary " + temp_path_ + ")", err);
  }
  return {};
}

BoxFileResult<void> AtomicFile::close(bool durable) {
  if (failed_) return boxfile_error(BoxFileErrc::kIo, path_ + ": an earlier write failed");
  if (fd_ < 0) return {};
  WINDLOG_TRY(flush());
  if (durable && ::fsync(fd_) != 0) {
    failed_ = true;
    return io_error(path_, "cannot fsync (temporary " + temp_path_ + ")", errno);
  }
  const int fd = fd_;
  fd_ = -1;
  // close() may report a deferred write error (NFS, a full quota): it counts as a failed write.
  if (::close(fd) != 0) {
    failed_ = true;
    return io_error(path_, "cannot close (temporary " + temp_path_ + ")", errno);
  }
  return {};
}

void AtomicFile::discard() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  ::unlink(temp_path_.c_str());
}

// --- AtomicOutput ----------------------------------------------------------------------------

BoxFileResult<AtomicFile*> AtomicOutput::create(const std::string& path) {
  if (state_ != State::kOpen)
    return boxfile_error(BoxFileErrc::kInvalidArgument,
                         path + ": the output set was already committed or abandoned");
  const std::string temp = temporary_sibling(path);
  if (temp.empty())
    return boxfile_error(BoxFileErrc::kInvalidArgument,
                         "'" + path + "': not a file name (empty or ends in '/')");
  for (const auto& f : files_)
    if (f->path() == path)
      return boxfile_error(BoxFileErrc::kInvalidArgument, path + ": named twice in one output set");
  const int fd = ::open(temp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
  if (fd < 0) return io_error(path, "cannot create the temporary " + temp, errno);
  files_.push_back(std::unique_ptr<AtomicFile>(
      new AtomicFile(path, temp, fd, options_.buffer_bytes > 0 ? options_.buffer_bytes : 1)));
  return files_.back().get();
}

BoxFileResult<void> AtomicOutput::commit() {
  if (state_ != State::kOpen)
    return boxfile_error(BoxFileErrc::kInvalidArgument,
                         "an output set committed twice, or after it was abandoned");
  for (auto& f : files_) {
    auto closed = f->close(options_.durable);
    if (!closed) {
      abort();
      return closed;
    }
  }
  // rename() cannot put a file over a directory; find that before the first rename, so that a
  // set never stops half renamed for a reason that was knowable in advance.
  for (auto& f : files_) {
    struct stat st {};
    if (::lstat(f->path().c_str(), &st) == 0 && S_ISDIR(st.st_mode)) {
      auto error = io_error(f->path(), "cannot replace", EISDIR);
      abort();
      return error;
    }
  }
  for (std::size_t i = 0; i < files_.size(); ++i) {
    if (::rename(files_[i]->temp_path().c_str(), files_[i]->path().c_str()) != 0) {
      const int err = errno;
      auto error =
          io_error(files_[i]->path(),
                   "cannot rename the temporary " + files_[i]->temp_path() + " into place", err);
      for (std::size_t j = 0; j < i; ++j) ::unlink(files_[j]->path().c_str());
      for (std::size_t j = i; j < files_.size(); ++j) files_[j]->discard();
      files_.clear();
      state_ = State::kAbandoned;
      return error;
    }
  }
  state_ = State::kCommitted;
  if (options_.durable) {
    std::vector<std::string> dirs;
    for (const auto& f : files_) {
      std::string d = parent_of(f->path());
      bool seen = false;
      for (const auto& e : dirs) seen = seen || e == d;
      if (!seen) dirs.push_back(std::move(d));
    }
    for (const auto& d : dirs)
      if (const int err = sync_directory(d))
        return io_error(d.empty() ? "." : d, "cannot fsync the directory after the rename", err);
  }
  files_.clear();
  return {};
}

void AtomicOutput::abort() {
  if (state_ != State::kOpen) return;
  for (auto& f : files_) f->discard();
  files_.clear();
  state_ = State::kAbandoned;
}

BoxFileResult<void> write_file_atomically(const std::string& path, std::string_view bytes,
                                          AtomicOptions options) {
  AtomicOutput out(options);
  auto file = out.create(path);
  WINDLOG_TRY(file);
  WINDLOG_TRY((*file)->write(bytes));
  return out.commit();
}

// --- AtomicDirectory -------------------------------------------------------------------------

BoxFileResult<AtomicDirectory> AtomicDirectory::create(const std::string& path) {
  const std::string temp = temporary_sibling(path);
  if (temp.empty())
    return boxfile_error(BoxFileErrc::kInvalidArgument,
                         "'" + path + "': not a directory name (empty or ends in '/')");
  struct stat st {};
  if (::lstat(path.c_str(), &st) == 0)
    return boxfile_error(BoxFileErrc::kExists,
                         path +
                             ": already exists; a new output directory is never merged into "
                             "or replaced (remove it or choose another name)");
  if (::mkdir(temp.c_str(), 0777) != 0)
    return io_error(path, "cannot create the temporary directory " + temp, errno);
  return AtomicDirectory(path, temp);
}

AtomicDirectory::AtomicDirectory(AtomicDirectory&& other) noexcept
    : path_(std::move(other.path_)),
      temp_path_(std::move(other.temp_path_)),
      released_(other.released_) {
  other.released_ = true;  // the moved-from object owns nothing
}

AtomicDirectory& AtomicDirectory::operator=(AtomicDirectory&& other) noexcept {
  if (this != &other) {
    abort();
    path_ = std::move(other.path_);
    temp_path_ = std::move(other.temp_path_);
    released_ = other.released_;
    other.released_ = true;
  }
  return *this;
}

std::string AtomicDirectory::file(std::string_view name) const {
  return (fs::path(temp_path_) / fs::path(name)).string();
}

BoxFileResult<void> AtomicDirectory::commit() {
  if (released_)
    return boxfile_error(BoxFileErrc::kInvalidArgument,
                         path_ + ": the output directory was already committed or abandoned");
  // RENAME_NOREPLACE: plain rename() would silently replace an empty directory that appeared at
  // path_ after create() checked.
  int rc = ::renameat2(AT_FDCWD, temp_path_.c_str(), AT_FDCWD, path_.c_str(), RENAME_NOREPLACE);
  int err = rc == 0 ? 0 : errno;
  if (rc != 0 && (err == EINVAL || err == ENOSYS)) {
    // A file system without RENAME_NOREPLACE: check, then rename (a narrow race, documented).
    struct stat st {};
    if (::lstat(path_.c_str(), &st) == 0) {
      err = EEXIST;
    } else {
      rc = ::rename(temp_path_.c_str(), path_.c_str());
      err = rc == 0 ? 0 : errno;
    }
  }
  if (err == EEXIST || err == ENOTEMPTY) {
    abort();
    return boxfile_error(BoxFileErrc::kExists,
                         path_ + ": appeared while the output was being written; not replaced");
  }
  if (err != 0) {
    auto error =
        io_error(path_, "cannot rename the temporary directory " + temp_path_ + " into place", err);
    abort();
    return error;
  }
  released_ = true;
  return {};
}

void AtomicDirectory::abort() {
  if (released_ || temp_path_.empty()) return;
  std::error_code ec;
  fs::remove_all(temp_path_, ec);
  released_ = true;
}

}  // namespace windlog::boxfile
