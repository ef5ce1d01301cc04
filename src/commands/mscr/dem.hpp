// `vedem mscr --dem SCENARIO.toml`: the MSCR protocol through the DEM of that scenario's specimen
// and plates, with the binder's fitted law in every bond (Model II, the scenario's alpha, delta
// calibrated on the specimen at 0.01 and 1 Hz so that the DEM modulus is the law's), linear bonds
// and flow-memory bonds (memory_strain = gamma_c), integrated by the scenario's time integrator
// (cvode: flow-memory bonds with KLU, the Jacobian at the state). Each run is compared with the
// macroscopic law under the same ramped load (experiment/mscr_test.hpp mscr_ramped_prediction).
#pragma once

#include <functional>
#include <string>

#include "vedem/commands/mscr.hpp"

namespace vedem::mscr_command {

MscrDemRun run_mscr_dem(const std::string& scenario_path, const calibrate::MscrPrediction& p,
                        const MscrProtocol& protocol,
                        const std::function<void(const std::string&)>& progress);

}  // namespace vedem::mscr_command
