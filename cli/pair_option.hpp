#pragma once
// "AxB" options (--grid 16x16, --spacing 0.5x1) of windlog subscribe and windlog box.

#include <optional>
#include <string>
#include <type_traits>
#include <utility>

namespace windlog::cli {

// "16x16" -> {16, 16}; "0.5" -> {0.5, 0.5} (one value stands for both). Integers must be whole
// (std::stol, so "16.5" fails); nullopt for anything that is not one or two numbers. The range
// is the caller's to check.
template <class T>
std::optional<std::pair<T, T>> parse_pair(const std::string& text) {
  const auto x = text.find('x');
  try {
    std::size_t used = 0;
    const std::string a = text.substr(0, x);
    const std::string b = x == std::string::npos ? a : text.substr(x + 1);
    T first, second;
    if constexpr (std::is_integral_v<T>) {
      first = static_cast<T>(std::stol(a, &used));
      if (used != a.size()) return std::nullopt;
      second = static_cast<T>(std::stol(b, &used));
    } else {
      first = std::stod(a, &used);
      if (used != a.size()) return std::nullopt;
      second = std::stod(b, &used);
    }
    if (used != b.size()) return std::nullopt;
    return std::pair{first, second};
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

}  // namespace windlog::cli
