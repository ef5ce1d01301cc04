// The outputs of `vedem verify` (commands/verify.hpp): DIR/summary.json and DIR/verify.csv from
// the finished run. Internal to the verify command.
#pragma once

#include "vedem/commands/verify.hpp"

namespace vedem::verify_command {

// Creates options.out_dir if missing and writes both files atomically.
void write_verify_outputs(const VerifyRun& run, const VerifyOptions& options);

}  // namespace vedem::verify_command
