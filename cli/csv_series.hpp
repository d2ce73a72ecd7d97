#pragma once
// Reading one numeric series from a CSV file (the input of `windlog fit`; format in
// docs/science.md). The first non-blank, non-comment line is the header. The series is the
// column named by the caller, else the column `speed_ms`, else the first column whose value on
// the first data row is a finite number. Every data row must then have a finite number in that
// column. Fields are split on ',' and trimmed; a field wrapped in double quotes is unwrapped
// (quoted commas are not supported). Blank lines and lines starting with '#' are skipped; CRLF is
// accepted.

#include <istream>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "common/expected.hpp"

namespace windlog::cli {

enum class CsvErrorCode {
  kOpenFailed,       // the file cannot be opened
  kNoHeader,         // empty file (no header line)
  kNoSuchColumn,     // the requested column is not in the header
  kNoNumericColumn,  // no column name requested, and none is numeric on the first data row
  kBadValue,         // a row's field is missing, empty, not a number, or not finite
  kNoData,           // a header but no data rows
};

struct CsvError {
  CsvErrorCode code;
  std::string message;  // "FILE:LINE: what" (LINE is 1-based, counting every physical line)
};

struct CsvSeries {
  std::string column;          // the column that was read
  std::vector<double> values;  // one per data row, in file order
};

// Reads `path`. column: nullopt for the default choice described above.
windlog::Expected<CsvSeries, CsvError> read_csv_series(const std::string& path,
                                                       const std::optional<std::string>& column);
// The same from a stream; source_name is used in messages in place of the file name.
windlog::Expected<CsvSeries, CsvError> parse_csv_series(std::istream& in,
                                                        std::string_view source_name,
                                                        const std::optional<std::string>& column);

}  // namespace windlog::cli
