#pragma once
// Integration-test harness (issue #5): real processes on loopback. Child processes with bounded
// waits, a free loopback port, a WebSocket client and an HTTP GET whose every read has a
// timeout. Header-only, so each *_test.cpp stays one executable.

#include <utility>  // before Asio (GCC 12, C++20)

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <boost/asio/connect.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace windlog::tests {

using namespace std::chrono_literals;
namespace fs = std::filesystem;

inline const std::string kWindlogd = WINDLOG_BINARY_DIR "/daemon/windlogd";
inline const std::string kSim = WINDLOG_BINARY_DIR "/drivers/sim/am4204-sim";
inline const std::string kWindlog = WINDLOG_BINARY_DIR "/cli/windlog";

// A fresh directory under /tmp, removed at destruction.
class TempDir {
 public:
  TempDir() {
    char tmpl[] = "/tmp/windlog-it-XXXXXX";
    path_ = ::mkdtemp(tmpl) ? fs::path(tmpl) : fs::path();
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

// A child process; stdout+stderr go to log_path. Killed (SIGKILL) at destruction if running.
class Process {
 public:
  Process(const std::vector<std::string>& argv, const fs::path& log_path) {
    pid_ = ::fork();
    if (pid_ == 0) {
      const int fd = ::open(log_path.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
      if (fd >= 0) {
        ::dup2(fd, 1);
        ::dup2(fd, 2);
      }
      std::vector<char*> args;
      for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
      args.push_back(nullptr);
      ::execv(args[0], args.data());
      ::_exit(127);
    }
  }
  ~Process() {
    if (running()) {
      ::kill(pid_, SIGKILL);
      wait_exit(5s);
    }
  }
  Process(const Process&) = delete;
  Process& operator=(const Process&) = delete;

  bool running() {
    if (pid_ <= 0 || exit_code_) return false;
    int status = 0;
    const pid_t r = ::waitpid(pid_, &status, WNOHANG);
    if (r == pid_) {
      exit_code_ = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
      return false;
    }
    return true;
  }
  void signal(int signo) {
    if (running()) ::kill(pid_, signo);
  }
  // The exit code (128 + signal if killed), or nullopt if still running after timeout.
  std::optional<int> wait_exit(std::chrono::milliseconds timeout) {
    const auto end = std::chrono::steady_clock::now() + timeout;
    while (running() && std::chrono::steady_clock::now() < end) std::this_thread::sleep_for(20ms);
    running();
    return exit_code_;
  }
  pid_t pid() const { return pid_; }

 private:
  pid_t pid_ = -1;
  std::optional<int> exit_code_;
};

inline bool wait_until(const std::function<bool()>& ok, std::chrono::milliseconds timeout,
                       std::chrono::milliseconds step = 50ms) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < end) {
    if (ok()) return true;
    std::this_thread::sleep_for(step);
  }
  return ok();
}

// A loopback port that was free a moment ago (the kernel does not hand it out again at once).
inline unsigned short free_port() {
  boost::asio::io_context io;
  boost::asio::ip::tcp::acceptor a(io, {boost::asio::ip::make_address("127.0.0.1"), 0});
  return a.local_endpoint().port();
}

inline std::string read_file(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// GET http://127.0.0.1:port/target; nullopt on any failure or after the timeout.
struct HttpResult {
  unsigned status = 0;
  std::string body;
};
inline std::optional<HttpResult> http_get(unsigned short port, const std::string& target,
                                          std::chrono::milliseconds timeout = 3s) {
  namespace beast = boost::beast;
  namespace http = beast::http;
  boost::asio::io_context io;
  beast::tcp_stream stream(io);
  std::optional<HttpResult> result;
  http::request<http::string_body> req{http::verb::get, target, 11};
  req.set(http::field::host, "127.0.0.1");
  http::response<http::string_body> res;
  beast::flat_buffer buffer;
  stream.expires_after(timeout);
  stream.async_connect(
      {boost::asio::ip::make_address("127.0.0.1"), port}, [&](beast::error_code ec) {
        if (ec) return;
        http::async_write(stream, req, [&](beast::error_code ec2, std::size_t) {
          if (ec2) return;
          http::async_read(stream, buffer, res, [&](beast::error_code ec3, std::size_t) {
            if (!ec3) result = HttpResult{res.result_int(), res.body()};
          });
        });
      });
  io.run_for(timeout + 500ms);
  return result;
}

inline std::optional<nlohmann::json> get_json(unsigned short port, const std::string& target) {
  auto r = http_get(port, target);
  if (!r || r->status != 200) return std::nullopt;
  auto j = nlohmann::json::parse(r->body, nullptr, false);
  if (j.is_discarded()) return std::nullopt;
  return j;
}

// A WebSocket client whose every read is bounded; after a timeout it is closed.
class WsClient {
 public:
  struct Message {
    bool text = false;
    std::string data;
  };

  // recv_buffer_bytes > 0 shrinks the socket's receive buffer (a deliberately slow client).
  bool connect(unsigned short port, const std::string& target = "/v1/stream",
               int recv_buffer_bytes = 0) {
    namespace beast = boost::beast;
    beast::error_code ec;
    auto& sock = ws_.next_layer();
    sock.open(boost::asio::ip::tcp::v4(), ec);
    if (ec) return false;
    if (recv_buffer_bytes > 0) {
      sock.set_option(boost::asio::socket_base::receive_buffer_size(recv_buffer_bytes), ec);
    }
    sock.connect({boost::asio::ip::make_address("127.0.0.1"), port}, ec);
    if (ec) return false;
    ws_.read_message_max(64 * 1024 * 1024);
    bool ok = false;
    ws_.async_handshake("127.0.0.1", target, [&](beast::error_code e) { ok = !e; });
    io_.restart();
    io_.run_for(3s);
    return ok;
  }

  bool send(const std::string& text) {
    bool ok = false;
    ws_.text(true);
    ws_.async_write(boost::asio::buffer(text),
                    [&](boost::beast::error_code e, std::size_t) { ok = !e; });
    io_.restart();
    io_.run_for(3s);
    return ok;
  }

  std::optional<Message> read(std::chrono::milliseconds timeout) {
    buffer_.clear();
    std::optional<Message> msg;
    bool done = false;
    ws_.async_read(buffer_, [&](boost::beast::error_code e, std::size_t) {
      done = true;
      if (!e) msg = Message{ws_.got_text(), boost::beast::buffers_to_string(buffer_.data())};
    });
    io_.restart();
    io_.run_for(timeout);
    if (!done) {
      boost::beast::error_code ec;
      ws_.next_layer().close(ec);  // the pending read completes with an error
      io_.restart();
      io_.run_for(1s);
    }
    return msg;
  }

  // The next text message with "type" == type (skipping frames and others), or nullopt.
  std::optional<nlohmann::json> read_json(const std::string& type,
                                          std::chrono::milliseconds timeout) {
    const auto end = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < end) {
      auto m = read(std::chrono::duration_cast<std::chrono::milliseconds>(
          end - std::chrono::steady_clock::now()));
      if (!m) return std::nullopt;
      if (!m->text) continue;
      auto j = nlohmann::json::parse(m->data, nullptr, false);
      if (!j.is_discarded() && j.value("type", "") == type) return j;
    }
    return std::nullopt;
  }

 private:
  boost::asio::io_context io_;
  boost::beast::websocket::stream<boost::asio::ip::tcp::socket> ws_{io_};
  boost::beast::flat_buffer buffer_;
};

// am4204-sim on a pty plus windlogd reading it, each with its own log in dir.
struct Station {
  fs::path dir, tty, db, sim_log;
  unsigned short port = 0;
  std::unique_ptr<Process> sim, daemon;

  // sim_args and daemon_args are appended to the defaults. True once the daemon answers HTTP.
  bool start(const fs::path& d, const std::vector<std::string>& sim_args,
             const std::vector<std::string>& daemon_args, bool with_sim = true) {
    dir = d;
    tty = dir / "tty";
    db = dir / "windlog.db";
    sim_log = dir / "sim.log";
    port = free_port();
    if (with_sim) {
      std::vector<std::string> s{kSim, "--link", tty.string(), "--log", sim_log.string()};
      s.insert(s.end(), sim_args.begin(), sim_args.end());
      sim = std::make_unique<Process>(s, dir / "sim.out");
      if (!wait_until([&] { return fs::exists(tty); }, 5s)) return false;
    }
    std::vector<std::string> a{kWindlogd,
                               "--config",
                               "/dev/null",
                               "--port",
                               with_sim ? tty.string() : (dir / "no-meter").string(),
                               "--db",
                               db.string(),
                               "--listen",
                               "127.0.0.1:" + std::to_string(port)};
    a.insert(a.end(), daemon_args.begin(), daemon_args.end());
    daemon = std::make_unique<Process>(a, dir / "windlogd.log");
    // Any HTTP answer (a 401 with a token configured) means the daemon is up.
    return wait_until([&] { return http_get(port, "/api/status").has_value(); }, 10s);
  }
  std::string daemon_log() const { return read_file(dir / "windlogd.log"); }
};

}  // namespace windlog::tests
