#include "protocol/client_message.hpp"

#include <cmath>
#include <nlohmann/json.hpp>

namespace windlog::protocol {
namespace {

using nlohmann::json;

ProtocolError bad_field(std::string field, std::string message) {
  return {ErrorCode::kBadField, std::move(field), std::move(message)};
}

// A bound as a client wrote it: integral values without a fraction ("256", not "256.0"), others
// in the shortest form that reads back exactly.
std::string bound_text(double x) {
  constexpr double kExactIntegers = 9007199254740992.0;  // 2^53
  if (std::isfinite(x) && x == std::trunc(x) && std::fabs(x) < kExactIntegers) {
    return std::to_string(static_cast<std::int64_t>(x));
  }
  return json(x).dump();
}

// "[lo, hi]", or "(lo, hi]" when lo_open.
std::string range_text(double lo, double hi, bool lo_open = false) {
  std::string text = lo_open ? "(" : "[";
  text.append(bound_text(lo)).append(", ").append(bound_text(hi)).append("]");
  return text;
}

// An integer field in [lo, hi]; JSON floats with an integral value are not accepted, so a client
// bug (sending 16.5) is named rather than silently truncated.
Expected<int, ProtocolError> int_field(const json& obj, const char* key, const std::string& path,
                                       int lo, int hi) {
  const auto it = obj.find(key);
  const std::string rule = path + " must be an integer in " + range_text(lo, hi);
  if (it == obj.end()) return unexpected(bad_field(path, "missing " + path + "; " + rule));
  if (!it->is_number_integer()) return unexpected(bad_field(path, rule));
  const auto value = it->get<std::int64_t>();
  if (value < lo || value > hi) return unexpected(bad_field(path, rule));
  return static_cast<int>(value);
}

// A finite number in (lo, hi] when lo_open, else [lo, hi].
Expected<double, ProtocolError> number_field(const json& obj, const char* key,
                                             const std::string& path, double lo, double hi,
                                             bool lo_open) {
  const auto it = obj.find(key);
  const std::string rule = path + " must be a number in " + range_text(lo, hi, lo_open);
  if (it == obj.end()) return unexpected(bad_field(path, "missing " + path + "; " + rule));
  if (!it->is_number()) return unexpected(bad_field(path, rule));
  const double value = it->get<double>();
  if (!std::isfinite(value) || value > hi || value < lo || (lo_open && value == lo)) {
    return unexpected(bad_field(path, rule));
  }
  return value;
}

// A set of names from `allowed` given as a JSON array of strings, no repeats.
template <std::size_t N>
Expected<std::array<bool, N>, ProtocolError> name_set(const json& value, const std::string& path,
                                                      const std::array<const char*, N>& allowed) {
  std::array<bool, N> seen{};
  std::string names;
  for (const char* a : allowed) {
    if (!names.empty()) names.append(", ");
    names.append("\"").append(a).append("\"");
  }
  const std::string rule = path + " must be an array of distinct names from " + names;
  if (!value.is_array()) return unexpected(bad_field(path, rule));
  for (const auto& item : value) {
    if (!item.is_string()) return unexpected(bad_field(path, rule));
    const auto& s = item.get_ref<const std::string&>();
    std::size_t k = 0;
    while (k < N && s != allowed[k]) ++k;
    if (k == N) {
      return unexpected(
          bad_field(path, std::string(rule).append("; got \"").append(s).append("\"")));
    }
    if (seen[k]) {
      return unexpected(
          bad_field(path, std::string(rule).append("; \"").append(s).append("\" repeated")));
    }
    seen[k] = true;
  }
  return seen;
}

Expected<ClientMessage, ProtocolError> parse_subscribe(const json& msg, const Limits& limits,
                                                       double default_height_m) {
  Subscription sub;
  const auto grid = msg.find("grid");
  if (grid == msg.end() || !grid->is_object()) {
    return unexpected(bad_field("grid", "grid must be an object {nx, ny, dx_m, dy_m}"));
  }
  auto nx = int_field(*grid, "nx", "grid.nx", 1, limits.max_nx);
  WINDLOG_TRY(nx);
  auto ny = int_field(*grid, "ny", "grid.ny", 1, limits.max_ny);
  WINDLOG_TRY(ny);
  if (static_cast<long>(*nx) * *ny > limits.max_grid_cells) {
    return unexpected(bad_field(
        "grid", "grid.nx * grid.ny must not exceed " + std::to_string(limits.max_grid_cells)));
  }
  auto dx = number_field(*grid, "dx_m", "grid.dx_m", kMinGridSpacingM, kMaxGridSpacingM, true);
  WINDLOG_TRY(dx);
  auto dy = number_field(*grid, "dy_m", "grid.dy_m", kMinGridSpacingM, kMaxGridSpacingM, true);
  WINDLOG_TRY(dy);
  sub.grid = {*nx, *ny, *dx, *dy};

  auto rate =
      number_field(msg, "rate_hz", "rate_hz", limits.min_rate_hz, limits.max_rate_hz, false);
  WINDLOG_TRY(rate);
  sub.rate_hz = *rate;

  if (msg.contains("height_m")) {
    auto h = number_field(msg, "height_m", "height_m", kMinHeightM, kMaxHeightM, false);
    WINDLOG_TRY(h);
    sub.height_m = *h;
  } else {
    sub.height_m = default_height_m;
  }

  if (const auto it = msg.find("components"); it != msg.end()) {
    auto set = name_set<2>(*it, "components", {"u", "v"});
    WINDLOG_TRY(set);
    if (!(*set)[0] && !(*set)[1]) {
      return unexpected(bad_field("components", "components must name at least one of u, v"));
    }
    sub.u = (*set)[0];
    sub.v = (*set)[1];
  }
  if (const auto it = msg.find("channels"); it != msg.end()) {
    auto set = name_set<2>(*it, "channels", {"samples", "fits"});
    WINDLOG_TRY(set);
    sub.samples = (*set)[0];
    sub.fits = (*set)[1];
  }
  if (const auto it = msg.find("encoding"); it != msg.end()) {
    const auto e = it->is_string() ? parse_encoding(it->get<std::string>()) : std::nullopt;
    if (!e) return unexpected(bad_field("encoding", R"(encoding must be "f32" or "f16")"));
    sub.encoding = *e;
  }
  if (const auto it = msg.find("token"); it != msg.end()) {
    if (!it->is_string()) return unexpected(bad_field("token", "token must be a string"));
    sub.token = it->get<std::string>();
  }
  return ClientMessage{SubscribeMsg{std::move(sub)}};
}

}  // namespace

std::string_view error_code_name(ErrorCode code) {
  switch (code) {
    case ErrorCode::kBadJson:
      return "bad_json";
    case ErrorCode::kBadMessage:
      return "bad_message";
    case ErrorCode::kUnknownType:
      return "unknown_type";
    case ErrorCode::kBadField:
      return "bad_field";
    case ErrorCode::kTooLarge:
      return "too_large";
    case ErrorCode::kUnauthorized:
      return "unauthorized";
    case ErrorCode::kLimit:
      return "limit";
  }
  return "unknown";
}

Expected<ClientMessage, ProtocolError> parse_client_message(std::string_view text,
                                                            const Limits& limits,
                                                            double default_height_m) {
  if (text.size() > limits.max_message_bytes) {
    return unexpected(ProtocolError{ErrorCode::kTooLarge, "",
                                    "message of " + std::to_string(text.size()) +
                                        " bytes exceeds max_message_bytes " +
                                        std::to_string(limits.max_message_bytes)});
  }
  // No exceptions escape: allow_exceptions=false yields a discarded value on a parse error.
  const json msg = json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (msg.is_discarded() || !msg.is_object()) {
    return unexpected(ProtocolError{ErrorCode::kBadJson, "", "message is not a JSON object"});
  }
  const auto type = msg.find("type");
  if (type == msg.end() || !type->is_string()) {
    return unexpected(
        ProtocolError{ErrorCode::kBadMessage, "type", "message needs a string field \"type\""});
  }
  const auto& name = type->get_ref<const std::string&>();
  if (name == "subscribe") return parse_subscribe(msg, limits, default_height_m);
  if (name == "unsubscribe") return ClientMessage{UnsubscribeMsg{}};
  if (name == "ping") {
    PingMsg ping;
    if (const auto id = msg.find("id"); id != msg.end()) ping.id_json = id->dump();
    return ClientMessage{ping};
  }
  return unexpected(ProtocolError{
      ErrorCode::kUnknownType, "type",
      "unknown message type \"" + name + "\" (expected subscribe, unsubscribe or ping)"});
}

SubscribeRequest subscribe_request(const Subscription& sub) {
  SubscribeRequest r;
  r.grid = sub.grid;
  r.rate_hz = sub.rate_hz;
  r.height_m = sub.height_m;
  r.components = ComponentSet{sub.u, sub.v};
  r.channels = ChannelSet{sub.samples, sub.fits};
  r.encoding = sub.encoding;
  r.token = sub.token;
  return r;
}

std::string subscribe_json(const SubscribeRequest& request) {
  const Grid& g = request.grid;
  json msg{{"type", "subscribe"},
           {"grid", {{"nx", g.nx}, {"ny", g.ny}, {"dx_m", g.dx_m}, {"dy_m", g.dy_m}}},
           {"rate_hz", request.rate_hz}};
  if (request.height_m) msg["height_m"] = *request.height_m;
  if (const auto& c = request.components) {
    json names = json::array();
    if (c->u) names.push_back("u");
    if (c->v) names.push_back("v");
    msg["components"] = std::move(names);
  }
  if (const auto& c = request.channels) {
    json names = json::array();
    if (c->samples) names.push_back("samples");
    if (c->fits) names.push_back("fits");
    msg["channels"] = std::move(names);
  }
  if (request.encoding) msg["encoding"] = encoding_name(*request.encoding);
  if (request.token) msg["token"] = *request.token;
  return msg.dump(-1, ' ', false, json::error_handler_t::replace);
}

}  // namespace windlog::protocol
