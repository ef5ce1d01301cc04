#include "vedem/run/mass_scale_json.hpp"

namespace vedem {

nlohmann::json mass_scale_choice_to_json(const MassScaleChoice& c) {
  nlohmann::json j{{"mass_scale", c.mass_scale},
                   {"measured_at_Hz", c.freq_Hz},
                   {"predicted_phase_error_deg", c.phase_error_deg},
                   {"predicted_modulus_error_rel", c.modulus_error_rel},
                   {"capped_at_max_scale", c.capped},
                   {"frequency_solves", c.solves},
                   {"wall_s", c.wall_s}};
  if (!c.capped)
    j["first_failing"] = {{"mass_scale", c.failed_scale},
                          {"phase_error_deg", c.failed_phase_error_deg},
                          {"modulus_error_rel", c.failed_modulus_error_rel}};
  return j;
}

}  // namespace vedem
