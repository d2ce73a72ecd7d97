#pragma once
// The samples CSV format shared by `windlog export` (writer) and `windlog import` (reader);
// docs/cli.md specifies it. Export writes exactly kSampleCsvHeader and rows formatted by
// format_sample_csv_row(), which the reader parses back to the same values, so an exported
// file re-imports and re-exports byte-identically.
//
// Reader: a header line naming the columns (any order): speed_ms (required); optionally one
// time column, t_ms (epoch ms, integer) or t_s (seconds from start_ms, decimal); temp_c (empty
// or "nan" = none); unit; flags (unsigned integer). Other columns are ignored. No quoting;
// fields are trimmed of spaces and tabs; CRLF and a UTF-8 BOM are accepted; blank lines are
// skipped. Without a time column, row i (0-based) is at start_ms + round(i * dt_s * 1000).

#include <cstdint>
#include <cstdio>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "common/expected.hpp"
#include "schema/records.hpp"

namespace windlog::store {

inline constexpr std::string_view kSampleCsvHeader = "t_ms,speed_ms,temp_c,unit,flags";

// Appends one row (no header) with '\n': t_ms, shortest round-trip speed, temp (empty if
// none), unit, flags.
void format_sample_csv_row(const SampleRow& row, std::string& out);

struct CsvError {
  std::int64_t line = 0;  // 1-based line of the input; 0 when not about one line (I/O)
  std::string message;
  std::string describe() const;  // "line 12: ..."
};

struct CsvReadOptions {
  std::int64_t start_ms = 0;  // origin of t_s and of --dt spacing
  double dt_s = 1.0;          // spacing when the file has no time column; > 0
};

// Parses one line at a time; keeps the header's column map and the row count.
class SampleCsvParser {
 public:
  explicit SampleCsvParser(CsvReadOptions options) : options_(options) {}

  // line without its '\n' (a trailing '\r' is dropped). Returns a sample for a data row,
  // nullopt for the header or a blank line, or an error naming line_no.
  Expected<std::optional<SampleRow>, CsvError> parse_line(std::string_view line,
                                                          std::int64_t line_no);
  bool has_header() const { return field_count_ > 0; }
  // Header columns this reader does not use (for a warning).
  const std::vector<std::string>& ignored_columns() const { return ignored_; }

 private:
  Expected<std::optional<SampleRow>, CsvError> parse_header(std::string_view line,
                                                            std::int64_t line_no);
  CsvReadOptions options_;
  std::size_t field_count_ = 0;
  int col_t_ms_ = -1, col_t_s_ = -1, col_speed_ = -1, col_temp_ = -1, col_unit_ = -1;
  int col_flags_ = -1;
  std::int64_t row_index_ = 0;
  std::vector<std::string> ignored_;
  std::vector<std::string_view> fields_;
};

// Called for each data row; returns an error message to stop the read (reported with the
// row's line number), or nullopt to go on.
using CsvRowSink = std::function<std::optional<std::string>(const SampleRow&)>;
// Called after each chunk with the number of input bytes consumed so far.
using CsvProgressSink = std::function<void(std::uint64_t bytes_read)>;

// Streams file through SampleCsvParser in fixed-size chunks (constant memory apart from one
// line). Returns the number of data rows delivered. An empty file or one with no header is an
// error.
Expected<std::int64_t, CsvError> read_sample_csv(std::FILE* file, CsvReadOptions options,
                                                 const CsvRowSink& on_row,
                                                 const CsvProgressSink& on_progress = {});
// The same over a whole buffer (tests, fuzzing).
Expected<std::int64_t, CsvError> read_sample_csv(std::string_view text, CsvReadOptions options,
                                                 const CsvRowSink& on_row);

}  // namespace windlog::store
