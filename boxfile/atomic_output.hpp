#pragma once
// Outputs that appear whole or not at all, and the error type of every boxfile call.
//
// A box file is large and slow to write, and a reader (OpenFAST, HAWC2, an engine's importer)
// cannot tell a truncated file from a short box. So nothing is written in place: each output
// goes to a temporary sibling in the same directory (".<name>.tmp-<pid>-<n>", hidden, on the
// same file system so that rename() is atomic), is flushed and closed with every error checked,
// and is renamed over its final name only then. A set of files that belong together (the three
// HAWC2 components and their snippets) is renamed only once every one of them was written; any
// failure, or destroying the set without commit(), removes every temporary. A directory output
// (a texture's frames) is built as a temporary sibling directory and renamed into place.
//
// Nothing here throws; every failure is a BoxFileError naming the path and the OS's reason.

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "common/expected.hpp"

namespace windlog::boxfile {

enum class BoxFileErrc {
  kIo,               // the OS refused an open, write, close, rename, mkdir or read
  kInvalidArgument,  // a box or option the format cannot hold (plane, sizes, non-finite values)
  kFormat,           // a file being read is not in the format (too short, bad ID, wrong size)
  kExists,           // the output must be new (a texture directory) and already exists
};

struct BoxFileError {
  BoxFileErrc code = BoxFileErrc::kIo;
  std::string message;  // "<path>: <what was being done>: <cause>"
};

template <class T>
using BoxFileResult = Expected<T, BoxFileError>;

inline Unexpected<BoxFileError> boxfile_error(BoxFileErrc code, std::string message) {
  return Unexpected<BoxFileError>{BoxFileError{code, std::move(message)}};
}

// kIo "<path>: <what>: <strerror(errnum)>".
Unexpected<BoxFileError> io_error(std::string_view path, std::string_view what, int errnum);

// The temporary sibling name of `path`: "<dir>/.<name>.tmp-<pid>-<n>", n counting per process.
// Empty if `path` has no file name (ends in '/', or is empty).
std::string temporary_sibling(const std::string& path);

struct AtomicOptions {
  // fsync() each file before the rename and the directory after it, so that the new content
  // survives a power cut. Off by default: it costs far more than the write for a large box.
  bool durable = false;
  std::size_t buffer_bytes = std::size_t{1} << 20;  // per file; larger writes bypass it
};

// One file of an AtomicOutput, open on its temporary. Owned by the set.
class AtomicFile {
 public:
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;
  ~AtomicFile();

  // Appends bytes. After a failure every later write fails too and commit() refuses.
  BoxFileResult<void> write(const void* data, std::size_t bytes);
  BoxFileResult<void> write(std::string_view text) { return write(text.data(), text.size()); }

  const std::string& path() const { return path_; }            // the final name
  const std::string& temp_path() const { return temp_path_; }  // where the bytes are now
  std::uint64_t bytes() const { return bytes_; }               // appended so far

 private:
  friend class AtomicOutput;
  AtomicFile(std::string path, std::string temp_path, int fd, std::size_t buffer_bytes);
  BoxFileResult<void> flush();
  BoxFileResult<void> close(bool durable);  // flush, fsync if durable, close; idempotent
  void discard();                           // close without checks and unlink the temporary

  std::string path_, temp_path_;
  int fd_ = -1;
  std::vector<char> buffer_;
  std::size_t used_ = 0;
  std::uint64_t bytes_ = 0;
  bool failed_ = false;
};

// A set of files committed together. Not movable (the AtomicFile pointers stay valid until the
// set is destroyed).
class AtomicOutput {
 public:
  explicit AtomicOutput(AtomicOptions options = {}) : options_(options) {}
  ~AtomicOutput() { abort(); }
  AtomicOutput(const AtomicOutput&) = delete;
  AtomicOutput& operator=(const AtomicOutput&) = delete;

  // Creates the temporary for `path` (O_EXCL, mode 0666 less the umask). The final name is not
  // touched until commit(). kIo if the directory does not exist or refuses; kInvalidArgument
  // for a path with no file name or one already in the set.
  BoxFileResult<AtomicFile*> create(const std::string& path);

  // Closes every file (checking flush, fsync and close), then renames each temporary over its
  // final name (an existing file is replaced). Any failure before the renames removes every
  // temporary and leaves every final name as it was. The renames themselves can fail only if
  // the directory changes under us; then the files renamed so far are removed again, so that
  // no mixed set is left (a file they replaced is lost). May be called once.
  BoxFileResult<void> commit();

  // Removes every temporary not yet renamed; the set then refuses create() and commit().
  // Called by the destructor.
  void abort();

  bool committed() const { return state_ == State::kCommitted; }

 private:
  enum class State { kOpen, kCommitted, kAbandoned };
  AtomicOptions options_;
  std::vector<std::unique_ptr<AtomicFile>> files_;
  State state_ = State::kOpen;
};

// One file, whole: `bytes` written through an AtomicOutput of one.
BoxFileResult<void> write_file_atomically(const std::string& path, std::string_view bytes,
                                          AtomicOptions options = {});

// A new directory, built under a temporary sibling name and renamed into place by commit().
// Destroying it without commit() removes the temporary and everything in it. Movable.
class AtomicDirectory {
 public:
  // kExists if `path` exists (as anything: a directory is never merged into or replaced);
  // kIo if the temporary cannot be made (the parent is missing, not a directory, read-only).
  static BoxFileResult<AtomicDirectory> create(const std::string& path);

  AtomicDirectory(AtomicDirectory&& other) noexcept;
  AtomicDirectory& operator=(AtomicDirectory&& other) noexcept;
  AtomicDirectory(const AtomicDirectory&) = delete;
  AtomicDirectory& operator=(const AtomicDirectory&) = delete;
  ~AtomicDirectory() { abort(); }

  const std::string& path() const { return path_; }
  const std::string& temp_path() const { return temp_path_; }
  // temp_path()/name: where to write a file that will be path()/name.
  std::string file(std::string_view name) const;

  // Renames the temporary to path() without replacing anything: kExists if something appeared
  // at path() meanwhile (the temporary is then removed).
  BoxFileResult<void> commit();
  void abort();  // removes the temporary (recursively) unless committed

 private:
  AtomicDirectory(std::string path, std::string temp_path)
      : path_(std::move(path)), temp_path_(std::move(temp_path)) {}
  std::string path_, temp_path_;
  bool released_ = false;  // committed, abandoned, or moved from: the temporary is not ours
};

}  // namespace windlog::boxfile
