#pragma once
// A replay input, read and checked before the daemon starts (and by --check-config): the whole
// file in memory, so that a bad file is refused with its line or byte offset before anything
// is recorded. docs/operations.md, "Replaying a capture or a CSV", is the specification.
//
//   capture  any name not ending in ".csv": the meter's raw bytes (tests/data/captures/*.bin,
//            am4204-sim --output). Lexed and decoded here once, as the serial transport would,
//            only to refuse a file with no speed reading at all; the replay decodes it again.
//   CSV      a name ending in ".csv" (any case): `windlog import`'s format (store/sample_csv.hpp),
//            which is what `windlog export` writes. Times must increase strictly.
//
// The replay clock starts at ReplayOptions::start (epoch ms or ISO-8601 UTC), else at now_ms
// rounded down to the second. It stamps the samples of a capture (speed reading k at
// start + 1000 k ms) and the rows of a CSV without a time column (row i at start + 1000 i) or
// with t_s (start + t_s); a CSV's t_ms is kept as recorded.

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "common/expected.hpp"
#include "daemon/replay_options.hpp"
#include "drivers/lutron/counters.hpp"
#include "store/records.hpp"

namespace windlog::daemon {

enum class ReplayFormat { kCapture, kCsv };
std::string_view replay_format_name(ReplayFormat f);  // "capture", "csv"

// ".csv" at the end of the name, in any case, is a CSV; anything else a capture.
ReplayFormat replay_format_of(std::string_view path);

struct ReplayData {
  std::string path;
  ReplayFormat format = ReplayFormat::kCapture;
  std::int64_t start_ms = 0;           // the replay clock's origin
  std::vector<std::uint8_t> bytes;     // capture: the file
  std::vector<store::SampleRow> rows;  // CSV: the rows, times strictly increasing
  // Capture: what one decoding pass found.
  lutron::FrameCounters counters;
  std::uint64_t readings = 0, speed_readings = 0;
  std::int64_t first_reject_offset = -1;  // byte offset of the first rejected candidate, or -1

  // The time of the first sample the replay stores: the first row's, or start_ms.
  std::int64_t first_t_ms() const;
  // Units of the replay position: bytes of a capture, rows of a CSV.
  std::uint64_t total() const;
};

// Errors name the file, and the line ("FILE:LINE: reason") or byte offset where there is one.
Expected<std::shared_ptr<const ReplayData>, std::string> load_replay(const ReplayOptions& options,
                                                                     std::int64_t now_ms);

// One line for the log and --check-config: format, size, what it holds, the clock's origin.
std::string describe_replay(const ReplayData& data);

}  // namespace windlog::daemon
