// mqtts: the publisher verifies the broker's certificate against mqtt.ca_file, and refuses a
// broker whose certificate that CA did not sign. The broker has a plain listener beside the TLS
// one, so that a plain Listener can see what arrived over TLS.
#include <gtest/gtest.h>

#include <fstream>

#include "mqtt/publisher.hpp"
#include "tests/broker.hpp"

namespace windlog::tests {
namespace {

// A CA and a server certificate for 127.0.0.1 signed by it, made with the openssl command.
bool make_certificates(const fs::path& dir, const std::string& name) {
  const std::string d = (dir / name).string();
  const std::string cmd = "cd '" + dir.string() + "' && " +
                          "openssl req -x509 -newkey rsa:2048 -nodes -days 2 -subj /CN=" + name +
                          "-ca -keyout '" + d + "-ca.key' -out '" + d + "-ca.crt' && " +
                          "openssl req -newkey rsa:2048 -nodes -subj /CN=127.0.0.1 -keyout '" + d +
                          "-server.key' -out '" + d + "-server.csr' && " +
                          "printf 'subjectAltName=IP:127.0.0.1\\n' > '" + d + "-ext.cnf' && " +
                          "openssl x509 -req -in '" + d + "-server.csr' -CA '" + d +
                          "-ca.crt' -CAkey '" + d + "-ca.key' -CAcreateserial -days 2 -extfile '" +
                          d + "-ext.cnf' -out '" + d + "-server.crt' && chmod 0644 '" + d + "'-*";
  // mosquitto started as root reads its certificates after dropping to its own user.
  fs::permissions(dir, fs::perms::owner_all | fs::perms::group_read | fs::perms::group_exec |
                           fs::perms::others_read | fs::perms::others_exec);
  return std::system(("(" + cmd + ") >/dev/null 2>&1").c_str()) == 0;
}

struct TlsBroker {
  unsigned short plain_port = 0, tls_port = 0;
  std::unique_ptr<Process> process;

  bool start(const fs::path& dir) {
    plain_port = free_port();
    tls_port = free_port();
    std::ofstream conf(dir / "tls.conf");
    conf << "persistence false\nlog_dest stderr\nallow_anonymous true\n"
         << "listener " << plain_port << " 127.0.0.1\n"
         << "listener " << tls_port << " 127.0.0.1\n"
         << "cafile " << (dir / "good-ca.crt").string() << "\n"
         << "certfile " << (dir / "good-server.crt").string() << "\n"
         << "keyfile " << (dir / "good-server.key").string() << "\n";
    conf.close();
    process = std::make_unique<Process>(
        std::vector<std::string>{"/usr/sbin/mosquitto", "-c", (dir / "tls.conf").string()},
        dir / "mosquitto.log");
    return wait_until(
               [&] {
                 return read_file(dir / "mosquitto.log")
                            .find("Opening ipv4 listen socket on port " +
                                  std::to_string(tls_port)) != std::string::npos;
               },
               10s) &&
           process->running();
  }
};

mqtt::ClientOptions tls_client(unsigned short port, const fs::path& ca) {
  mqtt::ClientOptions o;
  o.url = *mqtt::parse_broker_url("mqtts://127.0.0.1:" + std::to_string(port));
  o.client_id = "tls-test";
  o.ca_file = ca.string();
  o.reconnect_min_s = 0.1;
  o.reconnect_max_s = 0.3;
  return o;
}

TEST(MqttTls, PublishesOverTlsWithTheConfiguredCaAndRefusesAnotherCa) {
  TempDir dir;
  ASSERT_TRUE(make_certificates(dir.path(), "good")) << "openssl failed";
  ASSERT_TRUE(make_certificates(dir.path(), "other")) << "openssl failed";
  TlsBroker broker;
  ASSERT_TRUE(broker.start(dir.path())) << read_file(dir.path() / "mosquitto.log");
  Listener plain("mqtt://127.0.0.1:" + std::to_string(broker.plain_port), {"tls/#"});
  ASSERT_TRUE(wait_until([&] { return plain.connected(); }, 10s));

  auto good = mqtt::Publisher::start(tls_client(broker.tls_port, dir.path() / "good-ca.crt"), {});
  ASSERT_TRUE(good) << good.error();
  (*good)->publish("tls/sample", "over tls");
  EXPECT_TRUE(plain.wait_for("tls/sample", 10s)) << (*good)->status().last_error;
  EXPECT_EQ((*good)->status().state, "connected");
  (*good)->stop();

  // Signed by a CA the client was not given: the handshake fails and nothing is published.
  auto bad = mqtt::Publisher::start(tls_client(broker.tls_port, dir.path() / "other-ca.crt"), {});
  ASSERT_TRUE(bad) << bad.error();
  (*bad)->publish("tls/refused", "must not arrive");
  ASSERT_TRUE(wait_until([&] { return (*bad)->status().connect_failures >= 2; }, 10s));
  EXPECT_FALSE((*bad)->status().connected);
  EXPECT_EQ((*bad)->status().connects, 0u);
  EXPECT_FALSE((*bad)->status().last_error.empty());
  EXPECT_TRUE(plain.on("tls/refused").empty());
}

TEST(MqttTls, AnUnreadableCaFileIsRefusedWhenTheClientIsMade) {
  TempDir dir;
  auto made = mqtt::Publisher::start(tls_client(8883, dir.path() / "missing.crt"), {});
  ASSERT_FALSE(made);
  EXPECT_NE(made.error().find("TLS"), std::string::npos) << made.error();
}

}  // namespace
}  // namespace windlog::tests
