#include "schema/sample_csv.hpp"

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <vector>

namespace windlog::store {
namespace {

using LineResult = Expected<std::optional<SampleRow>, CsvError>;

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

void split(std::string_view line, std::vector<std::string_view>& out) {
  out.clear();
  for (;;) {
    const std::size_t comma = line.find(',');
    out.push_back(trim(line.substr(0, comma)));
    if (comma == std::string_view::npos) return;
    line.remove_prefix(comma + 1);
  }
}

Unexpected<CsvError> line_error(std::int64_t line_no, std::string message) {
  return Unexpected<CsvError>{CsvError{line_no, std::move(message)}};
}

template <class T>
bool parse_number(std::string_view text, T& value) {
  const char* end = text.data() + text.size();
  auto [ptr, ec] = std::from_chars(text.data(), end, value);
  return ec == std::errc() && ptr == end && !text.empty();
}

bool is_none(std::string_view text) {
  return text.empty() || text == "nan" || text == "NaN" || text == "NAN";
}

}  // namespace

void format_sample_csv_row(const SampleRow& row, std::string& out) {
  char buf[32];
  auto put = [&](auto value) {
    auto r = std::to_chars(buf, buf + sizeof buf, value);
    out.append(buf, r.ptr);
  };
  put(row.t_ms);
  out += ',';
  put(row.speed_ms);  // shortest form that parses back to the same double
  out += ',';
  if (!std::isnan(row.temp_c)) put(row.temp_c);
  out += ',';
  out += row.unit_code;
  out += ',';
  put(row.flags);
  out += '\n';
}

std::string CsvError::describe() const {
  return line > 0 ? "line " + std::to_string(line) + ": " + message : message;
}

LineResult SampleCsvParser::parse_header(std::string_view line, std::int64_t line_no) {
  if (line.size() >= 3 && std::memcmp(line.data(), "\xEF\xBB\xBF", 3) == 0) line.remove_prefix(3);
  split(line, fields_);
  for (std::size_t i = 0; i < fields_.size(); ++i) {
    const std::string_view name = fields_[i];
    int* col = name == "t_ms"       ? &col_t_ms_
               : name == "t_s"      ? &col_t_s_
               : name == "speed_ms" ? &col_speed_
               : name == "temp_c"   ? &col_temp_
               : name == "unit"     ? &col_unit_
               : name == "flags"    ? &col_flags_
                                    : nullptr;
    if (col == nullptr) {
      ignored_.emplace_back(name);
      continue;
    }
    if (*col >= 0) return line_error(line_no, "column '" + std::string(name) + "' appears twice");
    *col = static_cast<int>(i);
  }
  if (col_speed_ < 0) {
    return line_error(line_no, "header has no speed_ms column (found '" + std::string(line) + "')");
  }
  if (col_t_ms_ >= 0 && col_t_s_ >= 0) {
    return line_error(line_no, "header has both t_ms and t_s; keep one time column");
  }
  field_count_ = fields_.size();
  return std::optional<SampleRow>{};
}

LineResult SampleCsvParser::parse_line(std::string_view line, std::int64_t line_no) {
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  if (trim(line).empty()) return std::optional<SampleRow>{};
  if (!has_header()) return parse_header(line, line_no);

  split(line, fields_);
  if (fields_.size() != field_count_) {
    return line_error(line_no, "expected " + std::to_string(field_count_) + " fields, found " +
                                   std::to_string(fields_.size()));
  }
  SampleRow row;
  const std::string_view speed = fields_[static_cast<std::size_t>(col_speed_)];
  if (!parse_number(speed, row.speed_ms) || !std::isfinite(row.speed_ms) || row.speed_ms < 0) {
    return line_error(line_no, "speed_ms '" + std::string(speed) + "' is not a finite number >= 0");
  }
  if (col_t_ms_ >= 0) {
    const std::string_view t = fields_[static_cast<std::size_t>(col_t_ms_)];
    if (!parse_number(t, row.t_ms)) {
      return line_error(line_no, "t_ms '" + std::string(t) + "' is not an integer");
    }
  } else if (col_t_s_ >= 0) {
    const std::string_view t = fields_[static_cast<std::size_t>(col_t_s_)];
    double t_s = 0;
    // |t_s| < 1e15 s keeps start_ms + t_s * 1000 well inside int64.
    if (!parse_number(t, t_s) || !std::isfinite(t_s) || std::fabs(t_s) > 1e15) {
      return line_error(line_no, "t_s '" + std::string(t) + "' is not a number of seconds");
    }
    row.t_ms = options_.start_ms + std::llround(t_s * 1000.0);
  } else {
    row.t_ms =
        options_.start_ms + std::llround(static_cast<double>(row_index_) * options_.dt_s * 1000.0);
  }
  if (col_temp_ >= 0) {
    const std::string_view t = fields_[static_cast<std::size_t>(col_temp_)];
    if (!is_none(t) && (!parse_number(t, row.temp_c) || !std::isfinite(row.temp_c))) {
      return line_error(line_no, "temp_c '" + std::string(t) + "' is not a number or empty");
    }
    if (is_none(t)) row.temp_c = kNoTemperature;
  }
  if (col_unit_ >= 0) row.unit_code = fields_[static_cast<std::size_t>(col_unit_)];
  if (col_flags_ >= 0) {
    const std::string_view f = fields_[static_cast<std::size_t>(col_flags_)];
    if (!f.empty() && !parse_number(f, row.flags)) {
      return line_error(line_no, "flags '" + std::string(f) + "' is not an unsigned integer");
    }
  }
  ++row_index_;
  return std::optional<SampleRow>{std::move(row)};
}

namespace {

// Feeds complete lines of a growing input to the parser and the sink.
class LineFeeder {
 public:
  LineFeeder(CsvReadOptions options, const CsvRowSink& on_row)
      : parser_(options), on_row_(on_row) {}

  Expected<bool, CsvError> line(std::string_view text) {
    ++line_no_;
    auto parsed = parser_.parse_line(text, line_no_);
    if (!parsed) return Unexpected<CsvError>{parsed.error()};
    if (!*parsed) return true;
    if (auto message = on_row_(**parsed)) return line_error(line_no_, *message);
    ++rows_;
    return true;
  }
  // Splits chunk into lines; the unterminated tail is kept in carry_ for the next chunk.
  Expected<bool, CsvError> chunk(std::string_view data) {
    for (;;) {
      const std::size_t nl = data.find('\n');
      if (nl == std::string_view::npos) break;
      Expected<bool, CsvError> r = true;
      if (carry_.empty()) {
        r = line(data.substr(0, nl));
      } else {
        carry_.append(data.substr(0, nl));
        r = line(carry_);
        carry_.clear();
      }
      if (!r) return r;
      data.remove_prefix(nl + 1);
    }
    carry_.append(data);
    return true;
  }
  Expected<std::int64_t, CsvError> finish() {
    if (!carry_.empty()) {
      auto r = line(carry_);
      carry_.clear();
      if (!r) return Unexpected<CsvError>{r.error()};
    }
    if (!parser_.has_header()) return line_error(0, "no header line (empty file)");
    return rows_;
  }

 private:
  SampleCsvParser parser_;
  const CsvRowSink& on_row_;
  std::string carry_;
  std::int64_t line_no_ = 0;
  std::int64_t rows_ = 0;
};

}  // namespace

Expected<std::int64_t, CsvError> read_sample_csv(std::FILE* file, CsvReadOptions options,
                                                 const CsvRowSink& on_row,
                                                 const CsvProgressSink& on_progress) {
  constexpr std::size_t kChunkBytes = 1 << 20;
  std::vector<char> buffer(kChunkBytes);
  LineFeeder feeder(options, on_row);
  std::uint64_t total = 0;
  for (;;) {
    const std::size_t n = std::fread(buffer.data(), 1, buffer.size(), file);
    if (n > 0) {
      total += n;
      auto r = feeder.chunk(std::string_view(buffer.data(), n));
      if (!r) return Unexpected<CsvError>{r.error()};
      if (on_progress) on_progress(total);
    }
    if (n < buffer.size()) {
      if (std::ferror(file))
        return line_error(0, std::string("read error: ") + std::strerror(errno));
      break;
    }
  }
  return feeder.finish();
}

Expected<std::int64_t, CsvError> read_sample_csv(std::string_view text, CsvReadOptions options,
                                                 const CsvRowSink& on_row) {
  LineFeeder feeder(options, on_row);
  auto r = feeder.chunk(text);
  if (!r) return Unexpected<CsvError>{r.error()};
  return feeder.finish();
}

}  // namespace windlog::store
