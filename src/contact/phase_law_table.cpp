#include "vedem/contact/phase_law_table.hpp"

#include "vedem/core/error.hpp"

namespace vedem {

PhaseLawTable::PhaseLawTable(std::vector<std::string> phase_names)
    : names_(std::move(phase_names)) {}

std::string PhaseLawTable::phase_label(int phase) const {
  std::string s = "phase " + std::to_string(phase);
  if (phase >= 0 && phase < static_cast<int>(names_.size()) && !names_[phase].empty())
    s += " (" + names_[phase] + ")";
  return s;
}

void PhaseLawTable::set(int a, int b, ContactLaw law) {
  for (int p : {a, b})
    if (p < 0)
      throw Error("PhaseLawTable::set: phase index = " + std::to_string(p) +
                  " must be non-negative");
  laws_.insert_or_assign(key(a, b), std::move(law));
}

bool PhaseLawTable::contains(int a, int b) const { return laws_.count(key(a, b)) > 0; }

const ContactLaw& PhaseLawTable::at(int a, int b) const {
  const auto it = laws_.find(key(a, b));
  if (it == laws_.end())
    throw Error("PhaseLawTable: no contact law for the phase pair " + phase_label(a) + " - " +
                phase_label(b) + "; set one for this pair");
  return it->second;
}

}  // namespace vedem
