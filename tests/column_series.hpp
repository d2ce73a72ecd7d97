#pragma once
// Test-only: the series a one-column subscription streams (nx = 1, ny = rows; row j on lateral
// point j when dy_m = field.spacing_m), read from frames as docs/protocol.md describes, for the
// daemon's statistical end-to-end tests.

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <vector>

#include "daemon/config.hpp"
#include "daemon/live_model.hpp"
#include "protocol/field_frame.hpp"
#include "tests/harness.hpp"

namespace windlog::tests {

// The model a Station without a meter streams (harness defaults: 3 m, suburban, case 1 at its
// 3.81 m/s): the daemon's default model, never refitted.
inline daemon::LiveModel meterless_station_model() {
  daemon::Config config;
  config.site.height_m = 3;
  config.site.roughness_m = 0.3;
  config.model.default_model = "case1";
  config.model.default_speed_ms = 3.81;
  return daemon::default_model(config);
}

struct ColumnSeries {
  // u[row][k], v[row][k]: sequence k counted from the first frame (v empty unless streamed).
  std::vector<std::vector<double>> u, v;
  std::size_t received = 0;   // frames read; the rest of the k were skipped ticks
  bool default_model = true;  // every frame carried the default-model flag
};

// Reads frames until `samples` sequence numbers from the first are covered (at most 30 s), and
// fills skipped ticks linearly. Fatal failures (use ASSERT_NO_FATAL_FAILURE) on a stalled
// stream or an undecodable frame.
inline void read_column_series(WsClient& c, std::size_t rows, std::size_t samples,
                               ColumnSeries& out) {
  using namespace std::chrono_literals;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  out.u.assign(rows, std::vector<double>(samples, nan));
  out.v.assign(rows, std::vector<double>(samples, nan));
  out.received = 0;
  bool with_v = false;
  std::optional<std::uint64_t> seq0;
  const auto deadline = std::chrono::steady_clock::now() + 30s;
  while (std::chrono::steady_clock::now() < deadline) {
    auto m = c.read(2s);
    ASSERT_TRUE(m) << "stream stalled";
    if (m->text) continue;
    auto f = protocol::decode_field_frame(std::as_bytes(std::span(m->data.data(), m->data.size())));
    ASSERT_TRUE(f);
    out.default_model = out.default_model && (f->header.flags & protocol::kFlagDefaultModel);
    if (!seq0) seq0 = f->header.seq;
    const std::uint64_t k = f->header.seq - *seq0;
    if (k >= samples) break;
    with_v = !f->v.empty();
    for (std::size_t p = 0; p < rows; ++p) {
      out.u[p][k] = static_cast<double>(f->u[p]);
      if (with_v) out.v[p][k] = static_cast<double>(f->v[p]);
    }
    ++out.received;
  }
  if (!with_v) out.v.clear();
  for (auto* lines : {&out.u, &out.v}) {
    for (auto& s : *lines) {
      for (std::size_t k = 0; k < samples; ++k) {
        if (!std::isnan(s[k])) continue;
        std::size_t a = k, b = k;
        while (a > 0 && std::isnan(s[a])) --a;
        while (b + 1 < samples && std::isnan(s[b])) ++b;
        s[k] = std::isnan(s[a]) ? s[b] : std::isnan(s[b]) ? s[a] : 0.5 * (s[a] + s[b]);
      }
    }
  }
}

}  // namespace windlog::tests
