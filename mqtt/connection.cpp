#include "mqtt/connection.hpp"

#include <mosquitto.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <mutex>

namespace windlog::mqtt {
namespace {
std::mutex g_lib_mutex;
int g_lib_users = 0;
}  // namespace

LibraryUse::LibraryUse() {
  std::lock_guard lock(g_lib_mutex);
  if (g_lib_users++ == 0) mosquitto_lib_init();
}

LibraryUse::~LibraryUse() {
  std::lock_guard lock(g_lib_mutex);
  if (--g_lib_users == 0) mosquitto_lib_cleanup();
}

Expected<std::string, std::string> read_password_file(const std::string& path) {
  WINDLOG_TRY(check_readable(path, "password file"));
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  if (!line.empty() && line.back() == '\r') line.pop_back();
  if (line.empty()) return unexpected("password file " + path + ": the first line is empty");
  return line;
}

Expected<void, std::string> apply_broker_access(const BrokerAccess& in,
                                                const BrokerAccessNames& names,
                                                ClientOptions& out) {
  const std::string url_name = names.url, password_name = names.password_file,
                    ca_name = names.ca_file;
  auto url = parse_broker_url(in.url);
  if (!url) return unexpected(url_name + ": " + url.error());
  out.url = *url;
  out.username = in.username;
  out.password.clear();
  if (!in.password_file.empty()) {
    if (in.username.empty()) {
      return unexpected(password_name + " needs " + std::string(names.username));
    }
    auto password = read_password_file(in.password_file);
    if (!password) return unexpected(password_name + ": " + password.error());
    out.password = *password;
  }
  out.ca_file.clear();
  if (!in.ca_file.empty()) {
    if (!url->tls) return unexpected(ca_name + " needs an mqtts:// URL");
    if (auto ok = check_readable(in.ca_file, "CA file"); !ok) {
      return unexpected(ca_name + ": " + ok.error());
    }
    out.ca_file = in.ca_file;
  }
  return {};
}

Expected<void, std::string> check_readable(const std::string& path, const char* what) {
  std::ifstream in(path);
  if (!in) return unexpected(std::string(what) + " " + path + ": " + std::strerror(errno));
  char c;
  in.get(c);
  if (in.bad()) return unexpected(std::string(what) + " " + path + ": cannot be read");
  return {};
}

Expected<mosquitto*, std::string> new_client(const ClientOptions& o, void* userdata) {
  mosquitto* m =
      mosquitto_new(o.client_id.empty() ? nullptr : o.client_id.c_str(), o.clean_session, userdata);
  if (!m) return unexpected(std::string("mosquitto_new: ") + std::strerror(errno));
  auto fail = [m](const char* what, int rc) -> Expected<mosquitto*, std::string> {
    mosquitto_destroy(m);
    return unexpected(std::string(what) + ": " + error_text(rc));
  };
  int rc = mosquitto_int_option(m, MOSQ_OPT_PROTOCOL_VERSION, MQTT_PROTOCOL_V311);
  if (rc != MOSQ_ERR_SUCCESS) return fail("protocol version", rc);
  // Small messages at a steady rate: Nagle's delay would only add latency (tens of ms unpaced).
  rc = mosquitto_int_option(m, MOSQ_OPT_TCP_NODELAY, 1);
  if (rc != MOSQ_ERR_SUCCESS) return fail("TCP_NODELAY", rc);
  // libmosquitto's own in-flight window, the same as ours, so that it never queues internally.
  rc = mosquitto_max_inflight_messages_set(m, static_cast<unsigned>(std::max(1, o.max_inflight)));
  if (rc != MOSQ_ERR_SUCCESS) return fail("max in-flight", rc);
  if (!o.username.empty()) {
    rc = mosquitto_username_pw_set(m, o.username.c_str(),
                                   o.password.empty() ? nullptr : o.password.c_str());
    if (rc != MOSQ_ERR_SUCCESS) return fail("username", rc);
  }
  if (o.url.tls) {
    if (o.ca_file.empty()) {
      rc = mosquitto_int_option(m, MOSQ_OPT_TLS_USE_OS_CERTS, 1);
    } else {
      rc = mosquitto_tls_set(m, o.ca_file.c_str(), nullptr, nullptr, nullptr, nullptr);
    }
    if (rc != MOSQ_ERR_SUCCESS) return fail("TLS", rc);
  }
  if (o.will) {
    rc = mosquitto_will_set(m, o.will->topic.c_str(), static_cast<int>(o.will->payload.size()),
                            o.will->payload.data(), o.qos, o.will->retain);
    if (rc != MOSQ_ERR_SUCCESS) return fail("last will", rc);
  }
  return m;
}

std::string connack_reason(int code) {
  return std::string(mosquitto_connack_string(code)) + " (CONNACK " + std::to_string(code) + ")";
}

bool is_auth_refusal(int code) {
  return code == 4 || code == 5;
}

std::string error_text(int rc) {
  if (rc == MOSQ_ERR_ERRNO) return std::strerror(errno);
  return mosquitto_strerror(rc);
}

double backoff_s(const ClientOptions& o, int failures, double unit_random) {
  const double d =
      std::min(o.reconnect_max_s, o.reconnect_min_s * std::ldexp(1.0, std::min(failures, 30)));
  return d * (0.5 + 0.5 * std::clamp(unit_random, 0.0, 1.0));
}

}  // namespace windlog::mqtt
