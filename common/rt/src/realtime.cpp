// Real-time set-up (realtime.hpp).
#include "vigil/rt/realtime.hpp"

#include <sched.h>
#include <sys/mman.h>

#include <cerrno>
#include <cstddef>
#include <cstring>

namespace vigil::rt {
namespace {

/// Touches stack pages now so that the loop never page-faults on them.
void prefault_stack() noexcept {
  volatile unsigned char buf[256 * 1024];
  for (std::size_t i = 0; i < sizeof buf; i += 4096) buf[i] = 0;
}

}  // namespace

RtSetup setup_realtime(int priority) {
  RtSetup r;
  if (priority <= 0) {
    r.note = "real-time scheduling not requested (--rt-priority 0)";
    return r;
  }
  std::string why;
  if (mlockall(MCL_CURRENT | MCL_FUTURE) == 0) {
    r.memory_locked = true;
  } else {
    why += std::string("mlockall: ") + std::strerror(errno);
  }
  sched_param sp{};
  sp.sched_priority = priority;
  if (sched_setscheduler(0, SCHED_FIFO, &sp) == 0) {
    r.sched_fifo = true;
    r.priority = priority;
  } else {
    if (!why.empty()) why += "; ";
    why += std::string("SCHED_FIFO: ") + std::strerror(errno);
  }
  prefault_stack();
  if (r.sched_fifo && r.memory_locked) {
    r.note = "real-time: SCHED_FIFO priority " + std::to_string(priority) + ", memory locked";
  } else {
    r.note = std::string("real-time scheduling partly unavailable (") + why + "): running with " +
             (r.sched_fifo ? "SCHED_FIFO" : "the default scheduler") +
             (r.memory_locked ? ", memory locked" : ", memory not locked");
  }
  return r;
}

}  // namespace vigil::rt
