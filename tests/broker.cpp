#include "tests/broker.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>

#include <fstream>

namespace windlog::tests {
namespace {

bool accepts_tcp(unsigned short port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return false;
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(port);
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  const bool ok = ::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0;
  ::close(fd);
  return ok;
}

}  // namespace

bool Broker::start(const fs::path& dir, BrokerOptions options) {
  dir_ = dir;
  port_ = free_port();
  std::ofstream conf(dir / "mosquitto.conf");
  conf << "listener " << port_ << " 127.0.0.1\n"
       << "persistence false\n"
       << "log_dest stderr\n"
       << "log_type all\n"
       << "max_inflight_messages " << options.max_inflight << "\n"
       << "max_queued_messages " << options.max_queued_messages << "\n";
  // Started as root, mosquitto drops to the user "mosquitto", which cannot read the password
  // file in this private directory; staying root is harmless for a loopback test broker.
  if (::geteuid() == 0) conf << "user root\n";
  if (options.user.empty()) {
    conf << "allow_anonymous true\n";
  } else {
    // mosquitto 2 reads plain "user:password" lines only through mosquitto_passwd's hash.
    const fs::path pw = dir / "passwd";
    const std::string cmd = "/usr/bin/mosquitto_passwd -b -c '" + pw.string() + "' '" +
                            options.user + "' '" + options.password + "' >/dev/null 2>&1";
    if (std::system(cmd.c_str()) != 0) return false;
    conf << "allow_anonymous false\npassword_file " << pw.string() << "\n";
  }
  conf.close();
  return launch();
}

bool Broker::launch() {
  // Another test may take a port the moment it is free (a restart frees ours), so accepting
  // TCP is not proof: this mosquitto must have bound the port and still run a moment later.
  const std::size_t log_before = read_file(dir_ / "mosquitto.log").size();
  process_ = std::make_unique<Process>(
      std::vector<std::string>{"/usr/sbin/mosquitto", "-c", (dir_ / "mosquitto.conf").string()},
      dir_ / "mosquitto.log");
  const std::string opened = "listen socket on port " + std::to_string(port_) + ".";
  auto this_run = [&] {
    const std::string all = read_file(dir_ / "mosquitto.log");
    return all.size() > log_before ? all.substr(log_before) : std::string();
  };
  const bool up = wait_until(
      [&] {
        return !process_->running() ||
               (this_run().find(opened) != std::string::npos && accepts_tcp(port_));
      },
      10s);
  if (!up || !process_->running()) return false;
  std::this_thread::sleep_for(100ms);
  return process_->running() && this_run().find("Error") == std::string::npos;
}

void Broker::kill() {
  if (!process_) return;
  process_->signal(SIGKILL);
  process_->wait_exit(5s);
}

bool Broker::restart() {
  kill();
  // The port is ours to take again: nothing else was listening on it.
  return wait_until([&] { return launch(); }, 10s, 200ms);
}

void Broker::pause() {
  if (process_) process_->signal(SIGSTOP);
}

void Broker::resume() {
  if (process_) process_->signal(SIGCONT);
}

std::string Broker::log() const {
  return read_file(dir_ / "mosquitto.log");
}

Broker::~Broker() {
  if (process_) {
    resume();
    kill();
  }
}

Listener::Listener(const std::string& url, std::vector<std::string> filters,
                   const std::string& client_id, const std::string& username,
                   const std::string& password) {
  mqtt::ClientOptions o;
  o.url = *mqtt::parse_broker_url(url);
  o.client_id = client_id;
  o.username = username;
  o.password = password;
  o.reconnect_min_s = 0.1;
  o.reconnect_max_s = 0.5;
  auto sub = mqtt::Subscriber::create(o, std::move(filters), {});
  if (!sub) return;
  sub_ = std::move(*sub);
  thread_ = std::thread([this] {
    const mqtt::MessageFn record = [this](const mqtt::ReceivedMessage& m) {
      std::lock_guard lock(mutex_);
      heard_.push_back({std::string(m.topic), std::string(m.payload), m.retained});
    };
    while (!stop_.load()) {
      sub_->run_for(100ms, record);
      connected_.store(sub_->status().connected);
    }
  });
}

Listener::~Listener() {
  stop_.store(true);
  if (sub_) sub_->stop();
  if (thread_.joinable()) thread_.join();
}

std::vector<Heard> Listener::heard() const {
  std::lock_guard lock(mutex_);
  return heard_;
}

std::vector<Heard> Listener::on(const std::string& topic) const {
  std::lock_guard lock(mutex_);
  std::vector<Heard> out;
  for (const auto& h : heard_) {
    if (h.topic == topic) out.push_back(h);
  }
  return out;
}

std::optional<Heard> Listener::wait_for(const std::string& topic, std::chrono::milliseconds timeout,
                                        const std::function<bool(const Heard&)>& ok) {
  std::optional<Heard> found;
  wait_until(
      [&] {
        for (const auto& h : on(topic)) {
          if (!ok || ok(h)) found = h;
        }
        return found.has_value();
      },
      timeout);
  return found;
}

bool Listener::connected() const {
  return connected_.load();
}

}  // namespace windlog::tests
