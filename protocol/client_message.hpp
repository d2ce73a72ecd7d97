#pragma once
// Client -> server JSON messages of protocol v1 (docs/protocol.md section 3). The server parses
// and validates them against its limits: a message string in, a typed message or a typed error
// naming the offending field out; the connection survives every error returned here. Clients
// encode their subscribe with subscribe_json. Pure, no I/O.

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <variant>

#include "common/expected.hpp"
#include "protocol/frame_encoding.hpp"

namespace windlog::protocol {

// What the server accepts; announced in the hello.
struct Limits {
  int max_clients = 256;
  int max_nx = 256;
  int max_ny = 64;
  int max_grid_cells = 16384;
  double min_rate_hz = 1;
  double max_rate_hz = 60;
  std::size_t max_message_bytes = 4096;
  int queue_frames = 4;
};

inline constexpr double kMinGridSpacingM = 0.0;  // exclusive
inline constexpr double kMaxGridSpacingM = 1000.0;
inline constexpr double kMinHeightM = 0.01;
inline constexpr double kMaxHeightM = 200.0;

struct Grid {
  int nx = 0, ny = 0;
  double dx_m = 0, dy_m = 0;
  // clang-tidy 14 takes the literal 0 that a defaulted <=> compares against for a null pointer.
  auto operator<=>(const Grid&) const = default;  // NOLINT(modernize-use-nullptr)
};

struct Subscription {
  Grid grid;
  double rate_hz = 0;
  double height_m = 0;
  bool u = true, v = true;             // components
  bool samples = false, fits = false;  // channels
  FrameEncoding encoding = FrameEncoding::kF32;
  std::optional<std::string> token;
};

struct SubscribeMsg {
  Subscription sub;
};
struct UnsubscribeMsg {};
struct PingMsg {
  std::string id_json = "null";  // the client's id, re-serialised, echoed in the pong
};
using ClientMessage = std::variant<SubscribeMsg, UnsubscribeMsg, PingMsg>;

enum class ErrorCode {
  kBadJson,
  kBadMessage,
  kUnknownType,
  kBadField,
  kTooLarge,
  kUnauthorized,
  kLimit
};
std::string_view error_code_name(ErrorCode code);  // "bad_json", ... as on the wire

struct ProtocolError {
  ErrorCode code;
  std::string field;  // dotted path for kBadField, else empty
  std::string message;
};

// Parse one text message. default_height_m fills a missing height_m (the sensor height).
Expected<ClientMessage, ProtocolError> parse_client_message(std::string_view text,
                                                            const Limits& limits,
                                                            double default_height_m);

// The field components and JSON channels a client asks for (section 3).
struct ComponentSet {
  bool u = true, v = true;
};
struct ChannelSet {
  bool samples = false, fits = false;
};

// A subscribe as a client asks for it. An unset optional is left out of the message, so the
// server applies its default: the sensor height, both components, no channels, f32, no token.
struct SubscribeRequest {
  Grid grid;
  double rate_hz = 0;
  std::optional<double> height_m;
  std::optional<ComponentSet> components;  // sent as the names of the set members, u before v
  std::optional<ChannelSet> channels;      // likewise, samples before fits
  std::optional<FrameEncoding> encoding;   // "f32" or "f16"
  std::optional<std::string> token;
};

// The request that states every field of an accepted subscription (the token only if it has one).
SubscribeRequest subscribe_request(const Subscription& sub);

// The subscribe message as JSON text, keys in alphabetical order. Not validated here: the server's
// answer names whatever it refuses (an empty component set, for one). Never throws; invalid UTF-8
// in the token is replaced (U+FFFD), so such a token is refused by the server.
std::string subscribe_json(const SubscribeRequest& request);

}  // namespace windlog::protocol
