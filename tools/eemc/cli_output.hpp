#pragma once
// The files the CLI writes, and what an interruption leaves of them: nothing. Every output goes
// through writeOutputFile() (or writeOutputBvh()), which tells InterruptCleanup the name of its
// temporary file; the handler installInterruptCleanup() sets removes it before the process dies of
// the signal. This record of the write in flight is the CLI's own: the library keeps none.
#include <atomic>
#include <csignal>
#include <cstring>
#include <string>
#include <string_view>

#include <signal.h>
#include <unistd.h>

#include <eemc/bvh/bvh.hpp>
#include <eemc/core/result.hpp>

namespace eemc::cli {

// The temporary file of the write in flight (the CLI writes one file at a time, on one thread).
// pending() and settled() run on the writing thread, removePending() in a signal handler: it reads
// only the flag and the buffer, and calls only unlink(), which is async-signal-safe.
class InterruptCleanup final : public TemporaryFileWatcher {
 public:
  constexpr InterruptCleanup() = default;

  void pending(const char* path) noexcept override {
    state_.store(kNone);
    const std::size_t n = std::strlen(path);
    if (n >= sizeof path_) return;  // longer than any path the system takes: nothing to remove
    std::memcpy(path_, path, n + 1);
    state_.store(kReady);
  }
  void settled() noexcept override { state_.store(kNone); }
  void removePending() noexcept {
    if (state_.load() == kReady) ::unlink(path_);
  }

 private:
  static constexpr int kNone = 0, kReady = 1;
  static_assert(std::atomic<int>::is_always_lock_free, "a signal handler may only read a lock-free flag");
  std::atomic<int> state_{kNone};
  char path_[4096] = {};
};

inline constinit InterruptCleanup interruptCleanup;

// Every catchable signal whose default action ends the process, except the faults a sanitizer
// reports (SIGSEGV, SIGBUS, SIGFPE, SIGILL) and SIGTRAP, which belongs to debuggers: the handler removes the temporary file, then the process
// dies of the signal as its caller expects.
inline constexpr int kTerminatingSignals[] = {SIGHUP,  SIGINT,  SIGQUIT,   SIGTERM, SIGUSR1, SIGUSR2,
                                              SIGALRM, SIGPIPE, SIGVTALRM, SIGPROF, SIGXCPU, SIGABRT};

extern "C" inline void eemcCliOnTerminatingSignal(int sig) {
  interruptCleanup.removePending();
  std::signal(sig, SIG_DFL);
  std::raise(sig);  // blocked while the handler runs: delivered, with the default action, on return
}

// Installs the handler for kTerminatingSignals (a signal the caller had ignored, as nohup does, stays
// ignored). SIGXFSZ (a file size limit reached) is ignored instead: the write then fails with EFBIG,
// which the writer reports and cleans up after like any other write error.
inline void installInterruptCleanup() {
  for (const int sig : kTerminatingSignals) {
    struct sigaction old {};
    if (::sigaction(sig, nullptr, &old) == 0 && old.sa_handler == SIG_IGN) continue;
    struct sigaction sa {};
    sa.sa_handler = eemcCliOnTerminatingSignal;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = SA_RESTART;
    ::sigaction(sig, &sa, nullptr);
  }
  std::signal(SIGXFSZ, SIG_IGN);
}

inline const FileWriteOptions& cliWriteOptions() {
  static const FileWriteOptions options{&interruptCleanup};
  return options;
}

// What every command writes with: atomically, and cleaned up after when interrupted.
inline Status writeOutputFile(const std::string& path, std::string_view contents) { return writeFileAtomically(path, contents, cliWriteOptions()); }
inline Status writeOutputBvh(const std::string& path, const BvhClip& clip) { return writeBvhFile(path, clip, cliWriteOptions()); }

}  // namespace eemc::cli
