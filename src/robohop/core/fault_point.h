// Test-only fault injection, off unless its environment variables are set
// (read once per process):
//   ROBOHOP_FAULT_KILL_AT=N      the process kills itself with SIGKILL (as
//                                kill -9 would) at the N-th fault point (N >= 1)
//   ROBOHOP_FAULT_STOP_AT=N      the process stops itself with SIGSTOP at the
//                                N-th fault point (a test then acts while it
//                                holds its locks, and sends SIGCONT)
//   ROBOHOP_FAULT_SLEEP_MS=M     sleeps M ms (0..10000) at every fault point,
//                                to widen race windows in tests
//   ROBOHOP_FAULT_COUNT_FILE=F   writes the number of fault points passed to F
//                                at exit (to plan a kill schedule)
// Fault points are every write, sync, truncate and delete SQLite makes on a
// map's files (the storage module's VFS shim) and every step of
// AtomicFile::Commit. Counting is deterministic for a given command and input.
#pragma once

namespace robohop {

// True when any of the variables above is set.
bool FaultInjectionEnabled();
// Counts one fault point and acts on it as configured. Thread-safe.
void FaultPoint();

}  // namespace robohop
