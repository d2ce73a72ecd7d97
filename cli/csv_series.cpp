#include "cli/csv_series.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <utility>

namespace windlog::cli {
namespace {

std::string_view trim(std::string_view s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string_view::npos) return {};
  const auto e = s.find_last_not_of(" \t\r");
  s = s.substr(b, e - b + 1);
  if (s.size() >= 2 && s.front() == '"' && s.back() == '"') s = s.substr(1, s.size() - 2);
  return s;
}

std::vector<std::string_view> split(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t start = 0;
  while (true) {
    const auto comma = line.find(',', start);
    out.push_back(trim(line.substr(
        start, comma == std::string_view::npos ? std::string_view::npos : comma - start)));
    if (comma == std::string_view::npos) return out;
    start = comma + 1;
  }
}

// A finite number filling the whole field.
std::optional<double> parse_number(std::string_view field) {
  if (field.empty()) return std::nullopt;
  const std::string s(field);
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(s.c_str(), &end);
  if (end != s.c_str() + s.size() || errno == ERANGE || !std::isfinite(v)) return std::nullopt;
  return v;
}

bool skippable(std::string_view line) {
  const std::string_view t = trim(line);
  return t.empty() || t.front() == '#';
}

windlog::Unexpected<CsvError> fail(CsvErrorCode code, std::string_view source, std::size_t line,
                                   const std::string& what) {
  // Built with append: GCC 12 misreports -Wrestrict on chained std::string operator+ at -O3.
  std::string message(source);
  if (line > 0) message.append(":").append(std::to_string(line));
  message.append(": ").append(what);
  return windlog::unexpected(CsvError{code, std::move(message)});
}

}  // namespace

windlog::Expected<CsvSeries, CsvError> parse_csv_series(std::istream& in,
                                                        std::string_view source_name,
                                                        const std::optional<std::string>& column) {
  std::string line;
  std::size_t line_no = 0;
  std::vector<std::string> header;
  while (std::getline(in, line)) {
    ++line_no;
    if (skippable(line)) continue;
    for (std::string_view name : split(line)) header.emplace_back(name);
    break;
  }
  if (header.empty()) return fail(CsvErrorCode::kNoHeader, source_name, 0, "no header line");
  const std::size_t header_line = line_no;

  auto find = [&](std::string_view name) -> std::optional<std::size_t> {
    for (std::size_t i = 0; i < header.size(); ++i)
      if (header[i] == name) return i;
    return std::nullopt;
  };
  std::optional<std::size_t> index;
  if (column) {
    index = find(*column);
    if (!index)
      return fail(CsvErrorCode::kNoSuchColumn, source_name, header_line,
                  "no column '" + *column + "' in the header");
  } else {
    index = find("speed_ms");
  }

  CsvSeries series;
  while (std::getline(in, line)) {
    ++line_no;
    if (skippable(line)) continue;
    const auto fields = split(line);
    if (!index) {  // the first numeric column of the first data row
      for (std::size_t i = 0; i < fields.size() && i < header.size(); ++i)
        if (parse_number(fields[i])) {
          index = i;
          break;
        }
      if (!index)
        return fail(CsvErrorCode::kNoNumericColumn, source_name, line_no,
                    "no numeric column on the first data row (and no 'speed_ms' column)");
    }
    const std::string& name = header[*index];
    if (*index >= fields.size())
      return fail(CsvErrorCode::kBadValue, source_name, line_no,
                  "row has " + std::to_string(fields.size()) + " fields, column '" + name +
                      "' is field " + std::to_string(*index + 1));
    const auto v = parse_number(fields[*index]);
    if (!v)
      return fail(
          CsvErrorCode::kBadValue, source_name, line_no,
          "column '" + name + "': '" + std::string(fields[*index]) + "' is not a finite number");
    series.values.push_back(*v);
  }
  if (series.values.empty())
    return fail(CsvErrorCode::kNoData, source_name, line_no, "no data rows after the header");
  series.column = header[*index];
  return series;
}

windlog::Expected<CsvSeries, CsvError> read_csv_series(const std::string& path,
                                                       const std::optional<std::string>& column) {
  std::ifstream in(path);
  if (!in) return fail(CsvErrorCode::kOpenFailed, path, 0, "cannot open file");
  return parse_csv_series(in, path, column);
}

}  // namespace windlog::cli
