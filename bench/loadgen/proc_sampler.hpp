#pragma once
// CPU time and memory of another process, from Linux /proc (proc(5)), for the daemon under load.

#include <sys/types.h>
#include <optional>

namespace windlog::loadgen {

struct ProcSample {
  double cpu_s = 0;    // utime + stime (user + system CPU seconds since the process started)
  double rss_mib = 0;  // VmRSS: resident set now
  double hwm_mib = 0;  // VmHWM: peak resident set
  // Time its threads were runnable but waiting for a CPU (/proc/PID/task/*/schedstat, field 2,
  // summed over the threads alive now): how much a loaded machine delays it. NaN if unavailable.
  double run_delay_s = 0;
};

// nullopt when the process does not exist or its /proc files cannot be parsed.
std::optional<ProcSample> sample_process(pid_t pid);

// This process's own user + system CPU seconds (getrusage).
double self_cpu_s();

// run_delay_s as above, for any pid (getpid() for this process).
double run_delay_s(pid_t pid);

}  // namespace windlog::loadgen
