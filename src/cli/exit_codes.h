#pragma once
// Documented exit codes (README.md, "Exit codes"). Scripts and slicers rely on them.

#include "core/result.h"

namespace rolypoly::cli {

enum ExitCode : int {
  kExitOk = 0,
  kExitFailure = 1,          // unexpected internal failure
  kExitUsage = 2,            // bad command line
  kExitInput = 3,            // a file could not be read or parsed, or exceeds a limit
  kExitInvalidMesh = 4,      // the mesh cannot be made a closed solid
  kExitNotSelfRighting = 5,  // the design or print would not right itself / is infeasible
  kExitDevice = 6,           // printer port or USB failure, timeout
  kExitProtocol = 7,         // printer protocol failure or job aborted by the printer
  kExitCancelled = 8,        // the user cancelled
  kExitOutput = 9,           // an output file could not be written
};

ExitCode exit_code_for(ErrorCode code);

}  // namespace rolypoly::cli
