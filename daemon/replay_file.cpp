#include "daemon/replay_file.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <iterator>

#include "common/csv.hpp"
#include "drivers/lutron/parser.hpp"
#include "store/sample_csv.hpp"
#include "store/utc_time.hpp"

namespace windlog::daemon {
namespace {

constexpr std::int64_t kSecondMs = 1000;

std::int64_t floor_to_second(std::int64_t t_ms) {
  const std::int64_t q = t_ms / kSecondMs;
  return (t_ms % kSecondMs < 0 ? q - 1 : q) * kSecondMs;
}

Expected<std::int64_t, std::string> replay_start(const ReplayOptions& o, std::int64_t now_ms) {
  if (o.start.empty()) return floor_to_second(now_ms);
  if (auto t = store::parse_time_ms(o.start)) return *t;
  return unexpected("--replay-start: '" + o.start + "' is neither epoch ms nor ISO-8601 UTC");
}

// The unit codes the store accepts (store/samples.cpp), checked here so that a bad row is
// refused with its line before the daemon starts rather than dropped while it runs.
std::optional<std::string> bad_unit(const std::string& unit) {
  if (unit.size() > store::kMaxUnitCodeChars) return "unit '" + unit + "' is too long";
  for (char c : unit) {
    if (c < 0x21 || c > 0x7e || c == ',' || c == '"' || c == '\\') {
      return "unit '" + unit + "' must be printable ASCII without , \" or \\";
    }
  }
  return std::nullopt;
}

Expected<void, std::string> load_csv(ReplayData& d) {
  auto file = csv::open_file(d.path);
  if (!file) return unexpected(file.error().describe(d.path));
  store::CsvReadOptions options;
  options.start_ms = d.start_ms;
  options.dt_s = 1.0;
  auto read = store::read_sample_csv(
      file->get(), options, [&](const store::SampleRow& row) -> std::optional<std::string> {
        if (!d.rows.empty() && row.t_ms <= d.rows.back().t_ms) {
          return fmt::format("t_ms {} is not after the previous row's {}", row.t_ms,
                             d.rows.back().t_ms);
        }
        if (auto bad = bad_unit(row.unit_code)) return bad;
        d.rows.push_back(row);
        return std::nullopt;
      });
  if (!read) return unexpected(read.error().describe(d.path));
  if (d.rows.empty()) return unexpected(d.path + ": no data rows after the header");
  return {};
}

Expected<void, std::string> load_capture(ReplayData& d) {
  std::ifstream in(d.path, std::ios::binary);
  if (!in) return unexpected(d.path + ": cannot open: " + std::strerror(errno));
  d.bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  if (in.bad()) return unexpected(d.path + ": read error");
  lutron::FrameParser parser;
  std::size_t offset = 0;
  auto on_reading = [&](const lutron::Reading& r) {
    ++d.readings;
    if (r.kind() == lutron::Quantity::kSpeed) ++d.speed_readings;
  };
  auto on_reject = [&](lutron::FrameOutcome, std::size_t) {
    if (d.first_reject_offset < 0) d.first_reject_offset = static_cast<std::int64_t>(offset);
  };
  for (; offset < d.bytes.size(); ++offset) {
    parser.feed(std::span(d.bytes.data() + offset, 1), on_reading, on_reject);
  }
  parser.finish(on_reject);
  d.counters = parser.counters();
  if (d.speed_readings == 0) {
    return unexpected(fmt::format(
        "{}: no speed reading in {} bytes ({} frames decoded, {} rejected, {} garbage bytes): "
        "not a capture of the meter's bytes (a samples CSV must be named *.csv)",
        d.path, d.bytes.size(), d.counters.ok(), d.counters.rejected(), d.counters.garbage_bytes));
  }
  return {};
}

}  // namespace

std::string_view replay_format_name(ReplayFormat f) {
  return f == ReplayFormat::kCsv ? "csv" : "capture";
}

ReplayFormat replay_format_of(std::string_view path) {
  constexpr std::string_view kExt = ".csv";
  if (path.size() < kExt.size()) return ReplayFormat::kCapture;
  const auto tail = path.substr(path.size() - kExt.size());
  const bool csv = std::equal(tail.begin(), tail.end(), kExt.begin(), [](char a, char b) {
    return std::tolower(static_cast<unsigned char>(a)) == b;
  });
  return csv ? ReplayFormat::kCsv : ReplayFormat::kCapture;
}

std::int64_t ReplayData::first_t_ms() const {
  return format == ReplayFormat::kCsv && !rows.empty() ? rows.front().t_ms : start_ms;
}

std::uint64_t ReplayData::total() const {
  return format == ReplayFormat::kCsv ? rows.size() : bytes.size();
}

Expected<std::shared_ptr<const ReplayData>, std::string> load_replay(const ReplayOptions& options,
                                                                     std::int64_t now_ms) {
  auto data = std::make_shared<ReplayData>();
  data->path = options.path;
  data->format = replay_format_of(options.path);
  auto start = replay_start(options, now_ms);
  if (!start) return unexpected(start.error());
  data->start_ms = *start;
  auto loaded = data->format == ReplayFormat::kCsv ? load_csv(*data) : load_capture(*data);
  if (!loaded) return unexpected(loaded.error());
  return std::shared_ptr<const ReplayData>(std::move(data));
}

std::string describe_replay(const ReplayData& d) {
  if (d.format == ReplayFormat::kCsv) {
    return fmt::format("{}: csv, {} rows, {} .. {}", d.path, d.rows.size(),
                       store::format_utc_ms(d.rows.front().t_ms),
                       store::format_utc_ms(d.rows.back().t_ms));
  }
  std::string rejects = "none rejected";
  if (d.counters.rejected() > 0) {
    rejects = fmt::format("{} rejected (the first at byte {})", d.counters.rejected(),
                          d.first_reject_offset);
  }
  return fmt::format(
      "{}: capture, {} bytes, {} frames decoded ({} speed readings), {}, {} garbage bytes; "
      "replay clock from {}",
      d.path, d.bytes.size(), d.counters.ok(), d.speed_readings, rejects, d.counters.garbage_bytes,
      store::format_utc_ms(d.start_ms));
}

}  // namespace windlog::daemon
