#include "host/core/hdf5_probe.h"

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "base/error.h"

namespace oanet {
namespace {

// The child's answers; any other status (a signal, a sanitizer's exit code) is a crash.
constexpr int kRead = 0;
constexpr int kReadFailed = 17;  // an oanet::Error: the read here throws it, naming the cause

}  // namespace

void read_in_child(const std::string& path, const std::function<void()>& read) {
  const pid_t child = ::fork();
  OANET_CHECK(child >= 0, "cannot check '", path, "' before reading it: fork failed (",
              std::strerror(errno), ")");
  if (child == 0) {
    // The parent's handlers must not answer the child's crash or its alarm.
    for (int signal : {SIGSEGV, SIGBUS, SIGILL, SIGFPE, SIGABRT, SIGALRM})
      ::signal(signal, SIG_DFL);
    ::alarm(kProbeSeconds);
    int status = kRead;
    try {
      read();
    } catch (...) {  // the read here throws it again (an exception is no crash)
      status = kReadFailed;
    }
    ::_exit(status);  // no exit handlers: the parent's HDF5 state and buffers are not flushed
  }
  int status = 0;
  while (::waitpid(child, &status, 0) < 0)
    OANET_CHECK(errno == EINTR, "cannot check '", path, "' before reading it: waitpid failed (",
                std::strerror(errno), ")");
  if (WIFEXITED(status) && (WEXITSTATUS(status) == kRead || WEXITSTATUS(status) == kReadFailed))
    return;
  OANET_CHECK(!(WIFSIGNALED(status) && WTERMSIG(status) == SIGALRM), "'", path,
              "': the HDF5 library did not finish reading it in ", kProbeSeconds,
              " s (a loop in a corrupt or crafted file?); restore the file from a copy or write "
              "it again");
  throw Error(detail::concat(
      "'", path, "': the HDF5 library crashed reading it (",
      WIFSIGNALED(status)
          ? detail::concat("signal ", WTERMSIG(status), ", ", strsignal(WTERMSIG(status)))
          : detail::concat("exit status ", WEXITSTATUS(status)),
      ", in a child process checking the file); the file is corrupt or crafted: restore it "
      "from a copy or write it again"));
}

}  // namespace oanet
