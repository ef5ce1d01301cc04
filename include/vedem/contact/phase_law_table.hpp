// vedem::PhaseLawTable: the contact law of each unordered pair of phases (mastic-mastic,
// mastic-aggregate, aggregate-aggregate, particle-wall, ...). Phases are small non-negative
// integers with optional names for messages; the pair (a, b) is the pair (b, a). No equation, no
// units: it only maps a pair to a ContactLaw (contact_law.hpp).
#pragma once

#include <map>
#include <string>
#include <utility>
#include <vector>

#include "vedem/contact/contact_law.hpp"

namespace vedem {

class PhaseLawTable {
 public:
  PhaseLawTable() = default;
  // names[i] names phase i in error messages (e.g. {"mastic", "aggregate", "wall"}).
  explicit PhaseLawTable(std::vector<std::string> phase_names);

  // Sets (or replaces) the law of the pair {a, b}; a, b >= 0, else vedem::Error naming them.
  void set(int phase_a, int phase_b, ContactLaw law);
  bool contains(int phase_a, int phase_b) const;
  // The law of {a, b}; throws vedem::Error naming the pair when the table has none.
  const ContactLaw& at(int phase_a, int phase_b) const;
  std::size_t size() const { return laws_.size(); }
  // "phase 0 (mastic)" or "phase 3".
  std::string phase_label(int phase) const;

 private:
  static std::pair<int, int> key(int a, int b) {
    return a < b ? std::make_pair(a, b) : std::make_pair(b, a);
  }
  std::vector<std::string> names_;
  std::map<std::pair<int, int>, ContactLaw> laws_;
};

}  // namespace vedem
