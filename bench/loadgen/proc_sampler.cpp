#include "bench/loadgen/proc_sampler.hpp"

#include <sys/resource.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <sstream>
#include <string>

namespace windlog::loadgen {
namespace {

// "VmRSS:    12345 kB" -> MiB; nullopt if the key is absent.
std::optional<double> status_kib_field(const std::string& status, const std::string& key) {
  const auto at = status.find(key + ":");
  if (at == std::string::npos) return std::nullopt;
  std::istringstream in(status.substr(at + key.size() + 1));
  double kib = 0;
  if (!(in >> kib)) return std::nullopt;
  return kib / 1024.0;
}

// A whole /proc file (they are small and report a size of 0, so read until EOF); "" on error.
std::string read_proc_file(const std::string& path) {
  std::string text;
  std::FILE* f = std::fopen(path.c_str(), "r");
  if (!f) return text;
  char buf[4096];
  for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, f)) > 0;) text.append(buf, n);
  std::fclose(f);
  return text;
}

}  // namespace

std::optional<ProcSample> sample_process(pid_t pid) {
  const std::string dir = "/proc/" + std::to_string(pid);
  const std::string stat = read_proc_file(dir + "/stat");
  // The command name (field 2) may hold spaces and parentheses: fields resume after the LAST ')'.
  const auto close = stat.rfind(')');
  if (close == std::string::npos) return std::nullopt;
  std::istringstream fields(stat.substr(close + 1));
  std::string skip;
  for (int field = 3; field <= 13; ++field) fields >> skip;  // state .. cmajflt
  unsigned long long utime = 0, stime = 0;
  if (!(fields >> utime >> stime)) return std::nullopt;

  const std::string status = read_proc_file(dir + "/status");
  const auto rss = status_kib_field(status, "VmRSS");
  const auto hwm = status_kib_field(status, "VmHWM");
  if (!rss || !hwm) return std::nullopt;
  const double ticks = static_cast<double>(sysconf(_SC_CLK_TCK));
  return ProcSample{static_cast<double>(utime + stime) / ticks, *rss, *hwm, run_delay_s(pid)};
}

double run_delay_s(pid_t pid) {
  std::error_code ec;
  double total_ns = 0;
  bool any = false;
  const std::filesystem::path tasks = "/proc/" + std::to_string(pid) + "/task";
  for (const auto& task : std::filesystem::directory_iterator(tasks, ec)) {
    std::istringstream in(read_proc_file((task.path() / "schedstat").string()));
    double on_cpu_ns = 0, waiting_ns = 0;
    if (in >> on_cpu_ns >> waiting_ns) {
      total_ns += waiting_ns;
      any = true;
    }
  }
  return any ? total_ns * 1e-9 : std::numeric_limits<double>::quiet_NaN();
}

double self_cpu_s() {
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  auto seconds = [](const timeval& tv) {
    return static_cast<double>(tv.tv_sec) + static_cast<double>(tv.tv_usec) * 1e-6;
  };
  return seconds(ru.ru_utime) + seconds(ru.ru_stime);
}

}  // namespace windlog::loadgen
