// vedem run: the one JSON form of an automatic mass-scale choice
// (experiment/mass_scale_choice.hpp), as summary.json entries and bench.json report it: mass_scale
// [-], measured_at_Hz [Hz], predicted_phase_error_deg [deg], predicted_modulus_error_rel [-],
// capped_at_max_scale, frequency_solves, wall_s [s], and first_failing {mass_scale,
// phase_error_deg, modulus_error_rel} (absent when the search ended at its cap).
#pragma once

#include <nlohmann/json.hpp>

#include "vedem/experiment/mass_scale_choice.hpp"

namespace vedem {

nlohmann::json mass_scale_choice_to_json(const MassScaleChoice& choice);

}  // namespace vedem
