// Real-time set-up of a process: memory locked and SCHED_FIFO when permitted (docs/controller.md).
#pragma once

#include <string>

namespace vigil::rt {

/// Outcome of setting up real-time scheduling.
struct RtSetup {
  bool sched_fifo = false;
  int priority = 0;
  bool memory_locked = false;
  std::string note;  ///< one line: what was done or why not
};

/// mlockall(MCL_CURRENT | MCL_FUTURE) and SCHED_FIFO at `priority` for the calling thread (threads
/// it creates later inherit it), when permitted; prefaults 256 KiB of stack. priority <= 0: asks
/// for nothing. Never fails: without the privileges the note says what is missing and why.
RtSetup setup_realtime(int priority);

}  // namespace vigil::rt
