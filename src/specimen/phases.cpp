#include "vedem/specimen/phases.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>

#include "specimen/random_uniform.hpp"
#include "vedem/core/error.hpp"

namespace vedem {

namespace {
void require_phase_name(const std::string& label, const std::string& name) {
  if (name.empty()) throw Error(label + " is empty; a phase needs a name");
  for (char c : name)
    if (c == ' ' || c == '\t' || c == '\n' || c == '\r')
      throw Error(label + " = \"" + name + "\" must not contain whitespace");
}
}  // namespace

void assign_phases_random(Specimen& spec, const std::vector<std::string>& names,
                          const std::vector<double>& volume_fractions, unsigned seed) {
  if (names.empty()) throw Error("names is empty; at least the matrix phase is needed");
  if (volume_fractions.size() != names.size())
    throw Error("volume_fractions has " + std::to_string(volume_fractions.size()) +
                " entries, must have one per name (" + std::to_string(names.size()) + ")");
  double sum = 0.0;
  for (std::size_t p = 0; p < names.size(); ++p) {
    require_phase_name("names[" + std::to_string(p) + "]", names[p]);
    for (std::size_t q = 0; q < p; ++q)
      if (names[q] == names[p])
        throw Error("names[" + std::to_string(p) + "] = \"" + names[p] + "\" repeats names[" +
                    std::to_string(q) + "]");
    const double f = volume_fractions[p];
    if (!(f >= 0.0 && f <= 1.0))
      throw Error("volume_fractions[" + std::to_string(p) + "] = " + format_value(f) +
                  " must be in [0, 1]");
    sum += f;
  }
  if (!(std::abs(sum - 1.0) <= 1e-9))
    throw Error("sum of volume_fractions = " + format_value(sum) + " must be 1 (within 1e-9)");

  spec.phase_names = names;
  const std::size_t n = spec.particles.size();
  double total = 0.0;
  for (Particle& p : spec.particles) {
    p.phase = 0;
    total += p.mass_kg;
  }
  // Fisher-Yates shuffle with our own index mapping.
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::mt19937_64 engine(seed);
  for (std::size_t k = n; k > 1; --k)
    std::swap(order[k - 1], order[specimen_detail::uniform_index(engine, k)]);

  std::size_t next = 0;
  for (std::size_t phase = 1; phase < names.size(); ++phase) {
    const double target = volume_fractions[phase] * total;
    double volume = 0.0;
    while (next < n) {
      const double v = spec.particles[order[next]].mass_kg;
      if (!(volume + 0.5 * v < target)) break;  // adding would not bring it closer
      spec.particles[order[next]].phase = static_cast<int>(phase);
      volume += v;
      ++next;
    }
  }
}

void assign_phase_inclusions(Specimen& spec, const std::string& name,
                             const std::vector<std::pair<Vec3, double>>& spheres) {
  require_phase_name("name", name);
  for (std::size_t s = 0; s < spheres.size(); ++s) {
    for (int d = 0; d < 3; ++d)
      require_finite("spheres[" + std::to_string(s) + "].centre[" + std::to_string(d) + "]",
                     spheres[s].first[d]);
    require_non_negative_finite("spheres[" + std::to_string(s) + "].radius_m", spheres[s].second);
  }
  auto it = std::find(spec.phase_names.begin(), spec.phase_names.end(), name);
  const int phase = static_cast<int>(it - spec.phase_names.begin());
  if (it == spec.phase_names.end()) spec.phase_names.push_back(name);
  for (Particle& p : spec.particles) {
    for (const auto& [c, radius] : spheres) {
      const double dx = p.x_m[0] - c[0], dy = p.x_m[1] - c[1], dz = p.x_m[2] - c[2];
      if (dx * dx + dy * dy + dz * dz <= radius * radius) {
        p.phase = phase;
        break;
      }
    }
  }
}

}  // namespace vedem
