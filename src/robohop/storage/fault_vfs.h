// Private to the storage module: the test-only SQLite VFS shim that turns
// every write, sync, truncate and delete of a map's files into a
// robohop::FaultPoint (see core/fault_point.h).
#pragma once

namespace robohop::storage_internal {

// Registers the shim as SQLite's default VFS when fault injection is
// enabled; a no-op otherwise. Idempotent and thread-safe.
void InstallFaultVfsIfEnabled();

}  // namespace robohop::storage_internal
