// SIGINT, SIGTERM, SIGHUP (a closed terminal) and SIGUSR1 (a batch scheduler's warning) while
// `oanet train` runs. The first asks the trainer to stop after the step under way
// (Trainer::set_stop_request): it writes checkpoint_last.h5 and the command exits 128 + signal
// (130, 143, 129, 138) saying how to --resume;
// under mpirun every rank exits so, whichever rank the signal reached. A second ends the process at
// once, with the same code, after removing the temporaries of files being written
// (remove_pending_temporaries): every target is then the old file or the new one, and no .tmp
// is left behind.
#pragma once

namespace oanet::cli {

class StopSignals {
 public:
  StopSignals();   // installs the handlers
  ~StopSignals();  // restores the previous ones
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;

  // 0, or the first signal received.
  int received() const;
};

// "SIGINT", "SIGTERM", "SIGHUP", "SIGUSR1".
const char* signal_name(int signal);

}  // namespace oanet::cli
