// The specimens and DEM systems of a simulate study, and the item-naming helpers (study.hpp).
#include <chrono>

#include "commands/simulate/study.hpp"
#include "vedem/core/error.hpp"
#include "vedem/core/format.hpp"
#include "vedem/core/timing.hpp"

namespace vedem::simulate_command {

CaseSystems::CaseSystems(const Scenario& sc, std::vector<unsigned> seeds,
                         std::vector<std::optional<double>> temps, PackingMonitor monitor)
    : sc_(sc),
      seeds_(std::move(seeds)),
      temps_(std::move(temps)),
      monitor_(std::move(monitor)),
      spec_flags_(seeds_.size()),
      specimens_(seeds_.size()),
      sys_flags_(seeds_.size() * temps_.size()),
      systems_(seeds_.size() * temps_.size()) {}

const CaseSystem& CaseSystems::get(std::size_t seed_k, std::size_t temp_k) {
  const std::size_t k = seed_k * temps_.size() + temp_k;
  std::call_once(sys_flags_[k], [&] {
    const Scenario s = case_scenario(seed_k, temp_k);
    auto b = std::make_unique<CaseSystem>();
    b->built = &specimen(seed_k);
    b->materials = make_bond_materials(s, b->built->specimen);
    const auto t = std::chrono::steady_clock::now();
    b->sys = std::make_unique<DemSystem>(b->built->specimen, b->materials, make_system_options(s));
    b->system_s = seconds_since(t);
    if (b->sys->free_particles() == 0)
      throw Error(sc_.source +
                  ": [specimen] every particle touches a plate (no free particle): the test "
                  "needs a specimen at least three particle layers high");
    systems_[k] = std::move(b);
  });
  return *systems_[k];
}

Scenario CaseSystems::case_scenario(std::size_t seed_k, std::size_t temp_k) const {
  Scenario s = sc_;
  if (!sc_.specimen.seeds.empty()) s.specimen.random.seed = seeds_[seed_k];
  if (!sc_.test.temperatures_C.empty()) s.test.temp_C = temps_[temp_k];
  return s;
}

const BuiltSpecimen& CaseSystems::specimen(std::size_t seed_k) {
  std::call_once(spec_flags_[seed_k], [&] {
    specimens_[seed_k] =
        std::make_unique<BuiltSpecimen>(build_specimen(case_scenario(seed_k, 0), monitor_));
  });
  return *specimens_[seed_k];
}

std::string temp_tag(double T) {
  std::string s = format_value(T);
  for (char& c : s) {
    if (c == '.') c = 'p';
    if (c == '-') c = 'm';
    if (c == '+') c = 'p';
  }
  return "T" + s + "C";
}

json temp_json(const std::optional<double>& T) { return T ? json(*T) : json(nullptr); }

std::string temp_text(const std::optional<double>& T) {
  return T ? format_significant(*T, 4) + " C" : "Tref";
}

std::mutex& line_mutex() {
  static std::mutex m;
  return m;
}

}  // namespace vedem::simulate_command
