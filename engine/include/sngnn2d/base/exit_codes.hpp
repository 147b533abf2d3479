// The exit status of every program and sngnn2d subcommand, written once (docs/contributing.md
// and the README quote this table).
#pragma once

namespace sngnn2d {

enum ExitCode : int {
  kExitOk = 0,            ///< done: every input was processed
  kExitSomeFailed = 1,    ///< ran, but some inputs failed (each reported with its line or name)
  kExitUsage = 2,         ///< unusable options or input: nothing (more) was done
  kExitModelError = 3,    ///< the model file could not be loaded or does not fit the command
  kExitRuntimeError = 4,  ///< a failure while running (DDS entities, I/O), after start-up
};

}  // namespace sngnn2d
