#include "vedem/system/bond_material.hpp"

#include <algorithm>
#include <cmath>

#include "vedem/core/error.hpp"

namespace vedem {

void BondMaterial::validate() const {
  require_positive_finite("delta", delta);
  require_positive_finite("alpha", alpha);
  if (!normal.has_free_spring())
    throw Error("bond law kind '" + normal.kind() +
                "' has no free spring Em_Pa; a contact law needs one");
  if (tangential && !tangential->has_free_spring())
    throw Error("tangential bond law kind '" + tangential->kind() +
                "' has no free spring Em_Pa; a contact law needs one");
  if (friction_mu) require_non_negative_finite("friction_mu", *friction_mu);
  if (slip_time_s) {
    require_positive_finite("slip_time_s", *slip_time_s);
    if (!friction_mu)
      throw Error("slip_time_s = " + format_value(*slip_time_s) +
                  " is set but friction_mu is not: the slip time only acts with friction");
  }
  if (memory_strain && !(*memory_strain > 0.0 && std::isfinite(*memory_strain)))
    throw Error("memory_strain = " + format_value(*memory_strain) +
                " must be positive and finite (gamma_c [-], the flow strain over which a Kelvin "
                "element forgets 1 - 1/e of its stored strain)");
}

void WallLaw::validate() const {
  require_positive_finite("wall E_Pa", E_Pa);
  require_positive_finite("wall delta", delta);
  require_positive_finite("wall alpha", alpha);
}

BondMaterials::BondMaterials(std::optional<BondMaterial> default_law)
    : default_(std::move(default_law)) {
  if (default_) default_->validate();
}

void BondMaterials::set(int a, int b, BondMaterial law) {
  law.validate();
  pairs_.insert_or_assign({std::min(a, b), std::max(a, b)}, std::move(law));
}

const BondMaterial& BondMaterials::get(int a, int b, const std::string& name_a,
                                       const std::string& name_b) const {
  const auto it = pairs_.find({std::min(a, b), std::max(a, b)});
  if (it != pairs_.end()) return it->second;
  if (default_) return *default_;
  const auto label = [](int p, const std::string& n) {
    return n.empty() ? "phase " + std::to_string(p) : "phase '" + n + "'";
  };
  throw Error("no bond law is set for the pair " + label(a, name_a) + " - " + label(b, name_b));
}

BondMaterials BondMaterials::without_memory() const {
  BondMaterials out = *this;
  if (out.default_) out.default_->memory_strain.reset();
  for (auto& [k, law] : out.pairs_) law.memory_strain.reset();
  return out;
}

bool BondMaterials::has_memory() const {
  if (default_ && default_->memory_strain) return true;
  for (const auto& [k, law] : pairs_)
    if (law.memory_strain) return true;
  return false;
}

}  // namespace vedem
