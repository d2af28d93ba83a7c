#include "tools/cli/stop_signals.h"

#include <signal.h>
#include <unistd.h>

#include <csignal>

#include "base/atomic_file.h"

namespace oanet::cli {
namespace {

volatile std::sig_atomic_t first_signal = 0;
struct sigaction previous_int, previous_term, previous_hup, previous_usr1;

void on_signal(int signal) {
  if (first_signal == 0) {
    first_signal = signal;
    return;
  }
  remove_pending_temporaries();
  _exit(128 + signal);  // no exit handlers: HDF5's would flush a half-written file
}

}  // namespace

StopSignals::StopSignals() {
  first_signal = 0;
  struct sigaction action = {};
  action.sa_handler = on_signal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = SA_RESTART;  // the writes under way go on; only the loop looks at the flag
  sigaction(SIGINT, &action, &previous_int);
  sigaction(SIGTERM, &action, &previous_term);
  sigaction(SIGHUP, &action, &previous_hup);    // a closed terminal: checkpoint as for SIGTERM
  sigaction(SIGUSR1, &action, &previous_usr1);  // a scheduler's warning before it ends the job
}

StopSignals::~StopSignals() {
  sigaction(SIGINT, &previous_int, nullptr);
  sigaction(SIGTERM, &previous_term, nullptr);
  sigaction(SIGHUP, &previous_hup, nullptr);
  sigaction(SIGUSR1, &previous_usr1, nullptr);
}

int StopSignals::received() const { return first_signal; }

const char* signal_name(int signal) {
  return signal == SIGINT    ? "SIGINT"
         : signal == SIGTERM ? "SIGTERM"
         : signal == SIGHUP  ? "SIGHUP"
         : signal == SIGUSR1 ? "SIGUSR1"
                             : "a signal";
}

}  // namespace oanet::cli
