#include "vedem/io/material_file.hpp"

#include <toml++/toml.h>

#include <cmath>
#include <cstdio>
#include <set>
#include <sstream>
#include <vector>

#include "vedem/core/error.hpp"
#include "vedem/io/atomic_file.hpp"

namespace vedem::io {

namespace {

// ---------------------------------------------------------------- reading

class Reader {
 public:
  explicit Reader(const std::string& source) : src_(source) {}

  std::string at(const toml::node& n) const {
    const auto line = n.source().begin.line;
    return line > 0 ? src_ + ":" + std::to_string(line) + ": " : src_ + ": ";
  }

  // Rejects keys of `tbl` outside `allowed`.
  void only_keys(const toml::table& tbl, const std::string& name,
                 const std::set<std::string>& allowed, const std::string& why = "") const {
    for (auto&& [k, v] : tbl) {
      const std::string key(k.str());
      if (!allowed.count(key)) {
        std::string list;
        for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
        throw Error(at(v) + name + " unknown key '" + key + "'" + why + " (allowed: " + list + ")");
      }
    }
  }

  const toml::table* table(const toml::table& parent, const std::string& key,
                           const std::string& name) const {
    const toml::node* n = parent.get(key);
    if (!n) return nullptr;
    if (!n->is_table()) throw Error(at(*n) + name + " must be a table");
    return n->as_table();
  }

  std::optional<double> number(const toml::table& tbl, const std::string& key,
                               const std::string& name) const {
    const toml::node* n = tbl.get(key);
    if (!n) return std::nullopt;
    if (!n->is_number()) throw Error(at(*n) + name + " " + key + " must be a number");
    const auto v = n->value<double>();
    if (!v) throw Error(at(*n) + name + " " + key + " is an integer too large for a double");
    return *v;
  }

  double required_number(const toml::table& tbl, const std::string& key, const std::string& name,
                         const std::string& why) const {
    const auto v = number(tbl, key, name);
    if (!v) throw Error(at(tbl) + name + " needs " + key + " (" + why + ")");
    return *v;
  }

  double positive(const toml::table& tbl, const std::string& key, const std::string& name,
                  double v) const {
    require_in(
        tbl, key, name, v, [](double x) { return x > 0.0 && std::isfinite(x); },
        "positive and finite");
    return v;
  }
  double finite(const toml::table& tbl, const std::string& key, const std::string& name,
                double v) const {
    require_in(
        tbl, key, name, v, [](double x) { return std::isfinite(x); }, "finite");
    return v;
  }
  double non_negative(const toml::table& tbl, const std::string& key, const std::string& name,
                      double v) const {
    require_in(
        tbl, key, name, v, [](double x) { return x >= 0.0 && std::isfinite(x); },
        "non-negative and finite");
    return v;
  }

  template <class Pred>
  void require_in(const toml::table& tbl, const std::string& key, const std::string& name, double v,
                  Pred ok, const char* rule) const {
    if (!ok(v)) {
      const toml::node* n = tbl.get(key);
      throw Error((n ? at(*n) : at(tbl)) + name + " " + key + " = " + format_value(v) +
                  " must be " + rule);
    }
  }

  std::optional<std::string> string(const toml::table& tbl, const std::string& key,
                                    const std::string& name) const {
    const toml::node* n = tbl.get(key);
    if (!n) return std::nullopt;
    if (!n->is_string()) throw Error(at(*n) + name + " " + key + " must be a string");
    return *n->value<std::string>();
  }

  std::vector<double> number_array(const toml::table& tbl, const std::string& key,
                                   const std::string& name, const std::string& why) const {
    const toml::node* n = tbl.get(key);
    if (!n) throw Error(at(tbl) + name + " needs " + key + " (" + why + ")");
    if (!n->is_array()) throw Error(at(*n) + name + " " + key + " must be an array of numbers");
    std::vector<double> out;
    const toml::array& a = *n->as_array();
    for (std::size_t i = 0; i < a.size(); ++i) {
      const toml::node& e = *a.get(i);
      const std::string item = name + " " + key + "[" + std::to_string(i) + "]";
      if (!e.is_number()) throw Error(at(e) + item + " must be a number");
      const double v = *e.value<double>();
      if (!std::isfinite(v))
        throw Error(at(e) + item + " = " + format_value(v) + " must be finite");
      out.push_back(v);
    }
    return out;
  }

  const std::string& source() const { return src_; }

 private:
  std::string src_;
};

GKModel read_model(const Reader& r, const toml::table& m) {
  const std::string name = "[model]";
  r.only_keys(m, name, {"kind", "Em_Pa", "Cm_Pa_s", "kelvin"});
  const auto kind = r.string(m, "kind", name);
  if (!kind)
    throw Error(r.at(m) + name + " needs kind (gk | burgers | maxwell | kelvin | solid_gk)");
  const std::set<std::string> kinds{"gk", "burgers", "maxwell", "kelvin", "solid_gk"};
  if (!kinds.count(*kind))
    throw Error(r.at(*m.get("kind")) + name + " kind = \"" + *kind +
                "\" must be one of gk, burgers, maxwell, kelvin, solid_gk");

  std::optional<double> Em = r.number(m, "Em_Pa", name), Cm = r.number(m, "Cm_Pa_s", name);
  if (Em) r.positive(m, "Em_Pa", name, *Em);
  if (Cm) r.positive(m, "Cm_Pa_s", name, *Cm);

  std::vector<KelvinElement> kelvin;
  if (const toml::node* kn = m.get("kelvin")) {
    if (!kn->is_array())
      throw Error(r.at(*kn) + name + " kelvin must be an array of { E_Pa, C_Pa_s } tables");
    const toml::array& a = *kn->as_array();
    for (std::size_t i = 0; i < a.size(); ++i) {
      const toml::node& e = *a.get(i);
      const std::string item = name + " kelvin[" + std::to_string(i) + "]";
      if (!e.is_table()) throw Error(r.at(e) + item + " must be a table { E_Pa, C_Pa_s }");
      const toml::table& t = *e.as_table();
      r.only_keys(t, item, {"E_Pa", "C_Pa_s"});
      KelvinElement k;
      k.E_Pa = r.positive(t, "E_Pa", item, r.required_number(t, "E_Pa", item, "spring, Pa"));
      k.C_Pa_s =
          r.positive(t, "C_Pa_s", item, r.required_number(t, "C_Pa_s", item, "dashpot, Pa s"));
      kelvin.push_back(k);
    }
  }

  const std::string where = r.at(*m.get("kind")) + name + " kind = \"" + *kind + "\" ";
  const std::size_t n = kelvin.size();
  if (*kind == "kelvin") {
    if (Em) throw Error(where + "has no free spring: remove Em_Pa (or use kind = \"solid_gk\")");
    if (n == 0) throw Error(where + "needs at least one kelvin element");
  } else {
    if (!Em) throw Error(where + "needs Em_Pa (the free spring, Pa)");
  }
  if (*kind == "gk" || *kind == "burgers" || *kind == "maxwell") {
    if (!Cm)
      throw Error(where + "needs Cm_Pa_s (the free dashpot, Pa s; a solid is kind = \"solid_gk\")");
  }
  if (*kind == "solid_gk") {
    if (Cm) throw Error(where + "has no free dashpot: remove Cm_Pa_s (or use kind = \"gk\")");
    if (n == 0) throw Error(where + "needs at least one kelvin element");
  }
  if (*kind == "burgers" && n != 1)
    throw Error(where + "needs exactly 1 kelvin element, has " + std::to_string(n));
  if (*kind == "maxwell" && n != 0)
    throw Error(where + "has no kelvin elements, has " + std::to_string(n) +
                " (use kind = \"gk\")");
  return GKModel(Em, Cm, std::move(kelvin));
}

ShiftFunction read_shift(const Reader& r, const toml::table& s) {
  const std::string name = "[shift]";
  const auto kind = r.string(s, "kind", name);
  if (!kind) throw Error(r.at(s) + name + " needs kind (wlf | arrhenius | table | none)");
  std::set<std::string> keys{"kind", "vertical"};
  if (*kind == "wlf")
    keys.insert({"Tref_C", "C1", "C2"});
  else if (*kind == "arrhenius")
    keys.insert({"Tref_C", "Ea_J_mol"});
  else if (*kind == "table")
    keys.insert({"Tref_C", "T_C", "log10_aT"});
  else if (*kind == "none")
    keys.insert({"Tref_C"});
  else
    throw Error(r.at(*s.get("kind")) + name + " kind = \"" + *kind +
                "\" must be one of wlf, arrhenius, table, none");
  r.only_keys(s, name, keys, " for kind = \"" + *kind + "\"");

  const std::string where = r.at(*s.get("kind")) + name + " ";
  try {
    if (*kind == "wlf") {
      const double Tref = r.finite(
          s, "Tref_C", name, r.required_number(s, "Tref_C", name, "reference temperature, C"));
      const double C1 = r.positive(s, "C1", name, r.required_number(s, "C1", name, "WLF constant"));
      const double C2 =
          r.positive(s, "C2", name, r.required_number(s, "C2", name, "WLF constant, C"));
      return ShiftFunction::wlf(Tref, C1, C2);
    }
    if (*kind == "arrhenius") {
      const double Tref = r.finite(
          s, "Tref_C", name, r.required_number(s, "Tref_C", name, "reference temperature, C"));
      const double Ea = r.positive(
          s, "Ea_J_mol", name, r.required_number(s, "Ea_J_mol", name, "activation energy, J/mol"));
      return ShiftFunction::arrhenius(Tref, Ea);
    }
    if (*kind == "none") {
      const double Tref =
          r.finite(s, "Tref_C", name,
                   r.required_number(s, "Tref_C", name, "the temperature the model holds at, C"));
      return ShiftFunction::none(Tref);
    }
    // table
    auto T = r.number_array(s, "T_C", name, "temperatures, C");
    auto y = r.number_array(s, "log10_aT", name, "log10 of the shift factors");
    ShiftFunction f = ShiftFunction::table(std::move(T), std::move(y));
    if (const auto Tref = r.number(s, "Tref_C", name)) {
      r.finite(s, "Tref_C", name, *Tref);
      if (std::abs(*Tref - f.Tref_C()) > 1e-9 * std::max(1.0, std::abs(*Tref)))
        throw Error(r.at(*s.get("Tref_C")) + name + " Tref_C = " + format_value(*Tref) +
                    " must equal the temperature where the table's log10_aT crosses 0 (" +
                    format_value(f.Tref_C()) + ")");
    }
    return f;
  } catch (const Error& e) {
    const std::string msg = e.what();
    if (msg.rfind(r.source(), 0) == 0) throw;  // already located
    throw Error(where + msg);
  }
}

VerticalShift read_vertical(const Reader& r, const toml::table& v) {
  const std::string name = "[shift.vertical]";
  r.only_keys(v, name, {"T_C", "log10_bT"});
  VerticalShift out;
  out.T_C = r.number_array(v, "T_C", name, "temperatures, C");
  out.log10_bT = r.number_array(v, "log10_bT", name, "log10 of the vertical shift factors");
  try {
    out.validate(name.c_str());
  } catch (const Error& e) {
    throw Error(r.at(v) + e.what());
  }
  return out;
}

DemFactors read_dem(const Reader& r, const toml::table& d) {
  const std::string name = "[dem]";
  r.only_keys(d, name, {"delta", "alpha"});
  DemFactors out;
  if (auto x = r.number(d, "delta", name)) out.delta = r.positive(d, "delta", name, *x);
  if (auto x = r.number(d, "alpha", name)) out.alpha = r.positive(d, "alpha", name, *x);
  return out;
}

Provenance read_provenance(const Reader& r, const toml::table& p) {
  const std::string name = "[provenance]";
  r.only_keys(p, name,
              {"source_file", "material", "modulus", "model", "shift", "objective", "replicates",
               "created_by", "note", "err_Gstar_pct", "err_phase_pct", "err_phase_deg"});
  Provenance out;
  auto str = [&](const char* key, std::string& dst) {
    if (auto s = r.string(p, key, name)) dst = *s;
  };
  str("source_file", out.source_file);
  str("material", out.material);
  str("modulus", out.modulus);
  str("model", out.model);
  str("shift", out.shift);
  str("objective", out.objective);
  str("replicates", out.replicates);
  str("created_by", out.created_by);
  str("note", out.note);
  if (!out.modulus.empty() && out.modulus != "shear" && out.modulus != "axial")
    throw Error(r.at(*p.get("modulus")) + name + " modulus = \"" + out.modulus +
                "\" must be \"shear\" or \"axial\"");
  auto num = [&](const char* key, std::optional<double>& dst) {
    if (auto x = r.number(p, key, name)) dst = r.non_negative(p, key, name, *x);
  };
  num("err_Gstar_pct", out.err_Gstar_pct);
  num("err_phase_pct", out.err_phase_pct);
  num("err_phase_deg", out.err_phase_deg);
  return out;
}

// ---------------------------------------------------------------- writing

std::string num(double v) {
  std::string s = format_value(v);
  if (s.find_first_of(".eEni") == std::string::npos) s += ".0";  // keep it a TOML float
  return s;
}

std::string quoted(std::string_view s) {
  std::string out = "\"";
  for (char c : s) {
    switch (c) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\t':
        out += "\\t";
        break;
      case '\r':
        out += "\\r";
        break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04x", static_cast<unsigned>(c));
          out += buf;
        } else {
          out += c;
        }
    }
  }
  return out + "\"";
}

std::string array(const std::vector<double>& v) {
  std::string s = "[";
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + num(v[i]);
  return s + "]";
}

}  // namespace

MaterialFile parse_material_toml(std::string_view text, const std::string& source) {
  toml::table root;
  try {
    root = toml::parse(text, source);
  } catch (const toml::parse_error& e) {
    throw Error(source + ":" + std::to_string(e.source().begin.line) + ":" +
                std::to_string(e.source().begin.column) +
                ": TOML syntax: " + std::string(e.description()));
  }
  const Reader r(source);
  r.only_keys(root, "top level:", {"model", "shift", "dem", "provenance"});
  const toml::table* m = r.table(root, "model", "[model]");
  if (!m) throw Error(source + ": no [model] table (the macroscopic law is required)");
  MaterialFile out{read_model(r, *m), std::nullopt, std::nullopt, std::nullopt, std::nullopt};
  if (const toml::table* s = r.table(root, "shift", "[shift]")) {
    out.shift = read_shift(r, *s);
    if (const toml::table* v = r.table(*s, "vertical", "[shift.vertical]"))
      out.vertical = read_vertical(r, *v);
  }
  if (const toml::table* d = r.table(root, "dem", "[dem]")) out.dem = read_dem(r, *d);
  if (const toml::table* p = r.table(root, "provenance", "[provenance]"))
    out.provenance = read_provenance(r, *p);
  return out;
}

MaterialFile read_material_file(const std::string& path) {
  return parse_material_toml(read_text_file(path), path);
}

std::string material_toml(const MaterialFile& mf) {
  std::ostringstream o;
  const GKModel& g = mf.model;
  o << "# vedem material file. SI units: Pa, Pa s, degrees C, J/mol.\n"
    << "# J*(w) = 1/Em + 1/(i w Cm) + sum_i 1/(E_i + i w C_i); reduced frequency aT(T) w";
  if (mf.vertical) o << ", modulus bT(T) G*";
  o << ".\n[model]\nkind = " << quoted(g.kind()) << "\n";
  if (g.has_free_spring()) o << "Em_Pa = " << num(g.Em_Pa()) << "\n";
  if (g.has_free_dashpot()) o << "Cm_Pa_s = " << num(g.Cm_Pa_s()) << "\n";
  if (!g.kelvin().empty()) {
    o << "kelvin = [\n";
    for (const auto& k : g.kelvin())
      o << "  { E_Pa = " << num(k.E_Pa) << ", C_Pa_s = " << num(k.C_Pa_s)
        << " },  # tau = " << format_value(k.tau_s()) << " s\n";
    o << "]\n";
  }
  if (mf.vertical && !mf.shift)
    throw Error("material file: a vertical shift needs a [shift] function (its Tref)");
  if (mf.shift) {
    const ShiftFunction& s = *mf.shift;
    o << "\n[shift]\nkind = " << quoted(s.kind_name()) << "\nTref_C = " << num(s.Tref_C()) << "\n";
    switch (s.kind()) {
      case ShiftFunction::Kind::wlf:
        o << "C1 = " << num(s.C1()) << "\nC2 = " << num(s.C2_C()) << "\n";
        break;
      case ShiftFunction::Kind::arrhenius:
        o << "Ea_J_mol = " << num(s.Ea_J_mol()) << "\n";
        break;
      case ShiftFunction::Kind::table:
        o << "T_C = " << array(s.table_T_C()) << "\nlog10_aT = " << array(s.table_log10_aT())
          << "\n";
        break;
      case ShiftFunction::Kind::none:
        break;
    }
    if (mf.vertical) {
      mf.vertical->validate("material file vertical shift");
      o << "\n[shift.vertical]\nT_C = " << array(mf.vertical->T_C)
        << "\nlog10_bT = " << array(mf.vertical->log10_bT) << "\n";
    }
  }
  if (mf.dem && (mf.dem->delta || mf.dem->alpha)) {
    o << "\n[dem]\n";
    if (mf.dem->delta) o << "delta = " << num(*mf.dem->delta) << "\n";
    if (mf.dem->alpha) o << "alpha = " << num(*mf.dem->alpha) << "\n";
  }
  if (mf.provenance) {
    const Provenance& p = *mf.provenance;
    o << "\n[provenance]\n";
    auto str = [&](const char* key, const std::string& v) {
      if (!v.empty()) o << key << " = " << quoted(v) << "\n";
    };
    str("source_file", p.source_file);
    str("material", p.material);
    str("modulus", p.modulus);
    str("model", p.model);
    str("shift", p.shift);
    str("objective", p.objective);
    str("replicates", p.replicates);
    str("created_by", p.created_by);
    str("note", p.note);
    if (p.err_Gstar_pct) o << "err_Gstar_pct = " << num(*p.err_Gstar_pct) << "\n";
    if (p.err_phase_pct) o << "err_phase_pct = " << num(*p.err_phase_pct) << "\n";
    if (p.err_phase_deg) o << "err_phase_deg = " << num(*p.err_phase_deg) << "\n";
  }
  return o.str();
}

void write_material_file(const std::string& path, const MaterialFile& material) {
  write_file_atomic(path, material_toml(material));
}

}  // namespace vedem::io
