#pragma once
// One libmosquitto client handle set up from ClientOptions, for the publisher and the
// subscriber. Both drive it from one thread of their own with poll(2) on its socket
// (mosquitto_loop_read/write/misc), so that no libmosquitto thread runs and every callback
// comes on the owner's thread.

#include <string>

#include "common/expected.hpp"
#include "mqtt/client_options.hpp"

struct mosquitto;

namespace windlog::mqtt {

// libmosquitto's process-wide init and cleanup, once (thread-safe, reference counted).
class LibraryUse {
 public:
  LibraryUse();
  ~LibraryUse();
  LibraryUse(const LibraryUse&) = delete;
  LibraryUse& operator=(const LibraryUse&) = delete;
};

// A client handle with the options' credentials, TLS, will and in-flight limit applied;
// userdata is given to every callback. The error names what libmosquitto refused.
Expected<mosquitto*, std::string> new_client(const ClientOptions& options, void* userdata);

// Why the broker refused a connection (CONNACK code), in words, and whether it is about
// credentials or authorisation (codes 4 and 5), which no retry mends.
std::string connack_reason(int code);
bool is_auth_refusal(int code);

// libmosquitto's text for an error code, or for errno when the code is MOSQ_ERR_ERRNO.
std::string error_text(int rc);

// The jittered backoff of ClientOptions for the failures-th consecutive failure (from 0), in s.
double backoff_s(const ClientOptions& options, int failures, double unit_random);

}  // namespace windlog::mqtt
