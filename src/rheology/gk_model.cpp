#include "vedem/rheology/gk_model.hpp"

#include <cmath>
#include <limits>

#include "vedem/core/error.hpp"

namespace vedem {

GKModel::GKModel(std::optional<double> Em_Pa, std::optional<double> Cm_Pa_s,
                 std::vector<KelvinElement> kelvin)
    : Em_(Em_Pa), Cm_(Cm_Pa_s), kelvin_(std::move(kelvin)) {
  if (Em_) require_positive_finite("Em_Pa", *Em_);
  if (Cm_) require_positive_finite("Cm_Pa_s", *Cm_);
  for (std::size_t i = 0; i < kelvin_.size(); ++i) {
    const std::string k = "kelvin[" + std::to_string(i + 1) + "].";
    require_positive_finite(k + "E_Pa", kelvin_[i].E_Pa);
    require_positive_finite(k + "C_Pa_s", kelvin_[i].C_Pa_s);
  }
  if (!Em_ && !Cm_ && kelvin_.empty())
    throw Error(
        "a GK model needs at least one element (free spring, free dashpot or Kelvin element)");
  if (!Em_ && kelvin_.empty())
    throw Error("a GK model without a free spring needs at least one Kelvin element");
}

GKModel GKModel::generalized_kelvin(double Em_Pa, double Cm_Pa_s, std::vector<KelvinElement> k) {
  return GKModel(Em_Pa, Cm_Pa_s, std::move(k));
}
GKModel GKModel::solid(double Em_Pa, std::vector<KelvinElement> k) {
  return GKModel(Em_Pa, std::nullopt, std::move(k));
}
GKModel GKModel::burgers(double Em_Pa, double Cm_Pa_s, double E1_Pa, double C1_Pa_s) {
  return GKModel(Em_Pa, Cm_Pa_s, {KelvinElement{E1_Pa, C1_Pa_s}});
}
GKModel GKModel::maxwell(double Em_Pa, double Cm_Pa_s) { return GKModel(Em_Pa, Cm_Pa_s, {}); }
GKModel GKModel::kelvin_voigt(double E_Pa, double C_Pa_s) {
  return GKModel(std::nullopt, std::nullopt, {KelvinElement{E_Pa, C_Pa_s}});
}

double GKModel::Em_Pa() const {
  if (!Em_) throw Error("this " + kind() + " model has no free spring Em_Pa");
  return *Em_;
}
double GKModel::Cm_Pa_s() const {
  if (!Cm_) throw Error("this " + kind() + " model has no free dashpot Cm_Pa_s");
  return *Cm_;
}

std::string GKModel::kind() const {
  if (!Em_) return "kelvin";
  if (Cm_ && kelvin_.empty()) return "maxwell";
  if (Cm_ && kelvin_.size() == 1) return "burgers";
  if (!Cm_) return "solid_gk";
  return "gk";
}

int GKModel::parameter_count() const {
  return (Em_ ? 1 : 0) + (Cm_ ? 1 : 0) + 2 * static_cast<int>(kelvin_.size());
}

std::complex<double> GKModel::compliance(double omega) const {
  std::complex<double> J = 0.0;
  if (Em_) J += 1.0 / *Em_;
  if (Cm_) J += 1.0 / std::complex<double>(0.0, omega * *Cm_);
  for (const auto& k : kelvin_) J += 1.0 / std::complex<double>(k.E_Pa, omega * k.C_Pa_s);
  return J;
}

std::complex<double> GKModel::modulus(double omega) const { return 1.0 / compliance(omega); }
double GKModel::modulus_abs_Pa(double omega) const { return 1.0 / std::abs(compliance(omega)); }
double GKModel::phase_deg(double omega) const {
  const auto J = compliance(omega);
  return std::atan2(-J.imag(), J.real()) * 180.0 / kPi;
}
double GKModel::storage_Pa(double omega) const { return modulus(omega).real(); }
double GKModel::loss_Pa(double omega) const { return modulus(omega).imag(); }

double GKModel::creep_compliance(double t) const {
  double J = 0.0;
  if (Em_) J += 1.0 / *Em_;
  if (Cm_) J += t / *Cm_;
  // 1 - exp(-x) via expm1 keeps full relative accuracy for t << tau.
  for (const auto& k : kelvin_) J += -std::expm1(-t / k.tau_s()) / k.E_Pa;
  return J;
}

double GKModel::creep_rate(double t) const {
  double r = 0.0;
  if (Cm_) r += 1.0 / *Cm_;
  for (const auto& k : kelvin_) r += std::exp(-t / k.tau_s()) / k.C_Pa_s;
  return r;
}

double GKModel::equilibrium_modulus_Pa() const {
  if (Cm_) return 0.0;
  double J = Em_ ? 1.0 / *Em_ : 0.0;
  for (const auto& k : kelvin_) J += 1.0 / k.E_Pa;
  return 1.0 / J;
}

double GKModel::glassy_modulus_Pa() const {
  return Em_ ? *Em_ : std::numeric_limits<double>::infinity();
}

GKModel GKModel::scaled(double factor) const {
  require_positive_finite("scale factor", factor);
  std::optional<double> Em = Em_, Cm = Cm_;
  if (Em) *Em *= factor;
  if (Cm) *Cm *= factor;
  auto k = kelvin_;
  for (auto& e : k) {
    e.E_Pa *= factor;
    e.C_Pa_s *= factor;
  }
  return GKModel(Em, Cm, std::move(k));
}

GKModel GKModel::time_scaled(double aT) const {
  require_positive_finite("shift factor aT", aT);
  std::optional<double> Cm = Cm_;
  if (Cm) *Cm *= aT;
  auto k = kelvin_;
  for (auto& e : k) e.C_Pa_s *= aT;
  return GKModel(Em_, Cm, std::move(k));
}

}  // namespace vedem
