// Reading the scenario file (see vedem/scenario/scenario.hpp for the keys).
//
// Every table is read by one function that (1) rejects keys it does not know or that the chosen
// kind does not use, (2) reads each key with its type, range and default. The helpers of `Reader`
// make every message start with "<file>:<line>: " and name the table, the key and the value.
#include "vedem/scenario/scenario.hpp"

#include <toml++/toml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <set>
#include <sstream>

#include "vedem/core/error.hpp"
#include "vedem/core/format.hpp"
#include "vedem/io/atomic_file.hpp"
#include "vedem/scenario/material_at.hpp"

namespace vedem {

namespace {

std::string join(const std::vector<std::string>& items, const char* sep = ", ") {
  std::string out;
  for (const auto& s : items) out += (out.empty() ? "" : sep) + s;
  return out;
}

// A table being read: its node and its name as written in messages ("[test]",
// "[[specimen.phases]] #2").
struct Table {
  const toml::table* node = nullptr;
  std::string name;
};

class Reader {
 public:
  explicit Reader(std::string source) : src_(std::move(source)) {}

  const std::string& source() const { return src_; }

  // "<file>:<line>: " for a node, "<file>: " when it has no position.
  std::string at(const toml::node* n) const {
    const auto line = n ? n->source().begin.line : 0;
    return line > 0 ? src_ + ":" + std::to_string(line) + ": " : src_ + ": ";
  }

  // A node as TOML text, shortened, for messages.
  static std::string show(const toml::node& n) {
    std::string s;
    if (n.is_string()) {
      s = "\"" + *n.value<std::string>() + "\"";
    } else if (n.is_floating_point()) {
      s = format_value(*n.value<double>());
      if (s.find_first_of(".eEni") == std::string::npos) s += ".0";
    } else {
      std::ostringstream os;
      n.visit([&](const auto& v) { os << v; });
      s = os.str();
    }
    for (char& c : s)
      if (c == '\n') c = ' ';
    if (s.size() > 60) s = s.substr(0, 57) + "...";
    return s;
  }

  [[noreturn]] void fail(const Table& t, const std::string& key, const std::string& what) const {
    throw Error(at(t.node->get(key) ? t.node->get(key) : t.node) + t.name + " " + what);
  }

  // `known`: every key this table may hold; `used`: those the chosen kind uses (a known key
  // outside `used` is rejected with `kind_label`, e.g. "kind = \"dsr\"").
  void check_keys(const Table& t, const std::vector<std::string>& known,
                  const std::vector<std::string>& used, const std::string& kind_label) const {
    for (auto&& [k, v] : *t.node) {
      const std::string key(k.str());
      if (std::find(known.begin(), known.end(), key) == known.end())
        throw Error(at(&v) + t.name + " unknown key '" + key + "' (allowed: " + join(known) + ")");
      if (std::find(used.begin(), used.end(), key) == used.end())
        throw Error(at(&v) + t.name + " " + key + " = " + show(v) + " is not used with " +
                    kind_label + "; remove it (keys used: " + join(used) + ")");
    }
  }

  void check_keys(const Table& t, const std::vector<std::string>& known) const {
    check_keys(t, known, known, "");
  }

  // A sub-table (nullptr when absent); any other type is an error.
  Table table(const Table& parent, const std::string& key, const std::string& name) const {
    const toml::node* n = parent.node->get(key);
    if (!n) return Table{nullptr, name};
    if (!n->is_table())
      throw Error(at(n) + name + " must be a table, not " + key + " = " + show(*n));
    return Table{n->as_table(), name};
  }

  std::optional<double> number(const Table& t, const std::string& key) const {
    const toml::node* n = t.node->get(key);
    if (!n) return std::nullopt;
    if (!n->is_number()) fail(t, key, key + " = " + show(*n) + " must be a number");
    const auto v = n->value<double>();
    if (!v) fail(t, key, key + " = " + show(*n) + " must be a number a double can hold exactly");
    return v;
  }

  // A number that must satisfy `ok` (described by `rule`), or `fallback` when absent.
  template <class Pred>
  double number(const Table& t, const std::string& key, double fallback, Pred ok,
                const std::string& rule) const {
    const auto v = number(t, key);
    if (!v) return fallback;
    if (!ok(*v)) fail(t, key, key + " = " + format_value(*v) + " must be " + rule);
    return *v;
  }

  double positive(const Table& t, const std::string& key, double fallback) const {
    return number(
        t, key, fallback, [](double x) { return x > 0.0 && std::isfinite(x); },
        "positive and finite");
  }

  std::optional<std::int64_t> integer(const Table& t, const std::string& key) const {
    const toml::node* n = t.node->get(key);
    if (!n) return std::nullopt;
    if (!n->is_integer()) fail(t, key, key + " = " + show(*n) + " must be an integer");
    return n->value<std::int64_t>();
  }

  std::int64_t integer(const Table& t, const std::string& key, std::int64_t fallback,
                       std::int64_t lo, std::int64_t hi) const {
    const auto v = integer(t, key);
    if (!v) return fallback;
    if (*v < lo || *v > hi)
      fail(t, key,
           key + " = " + std::to_string(*v) + " must be an integer in [" + std::to_string(lo) +
               ", " + std::to_string(hi) + "]");
    return *v;
  }

  bool boolean(const Table& t, const std::string& key, bool fallback) const {
    const toml::node* n = t.node->get(key);
    if (!n) return fallback;
    if (!n->is_boolean()) fail(t, key, key + " = " + show(*n) + " must be true or false");
    return *n->value<bool>();
  }

  std::optional<std::string> string(const Table& t, const std::string& key) const {
    const toml::node* n = t.node->get(key);
    if (!n) return std::nullopt;
    if (!n->is_string()) fail(t, key, key + " = " + show(*n) + " must be a string");
    return *n->value<std::string>();
  }

  std::string nonempty_string(const Table& t, const std::string& key) const {
    auto s = string(t, key);
    if (s && s->empty()) fail(t, key, key + " = \"\" must not be empty");
    return s ? *s : std::string();
  }

  // One of `choices` (the first is the default when absent, unless `required`).
  std::string choice(const Table& t, const std::string& key,
                     const std::vector<std::string>& choices, bool required,
                     const std::string& what) const {
    const auto s = string(t, key);
    if (!s) {
      if (required)
        throw Error(at(t.node) + t.name + " " + key + " is required (" + what + ": " +
                    join(choices, " | ") + ")");
      return choices.front();
    }
    if (std::find(choices.begin(), choices.end(), *s) == choices.end())
      fail(t, key, key + " = \"" + *s + "\" must be one of " + join(choices, ", "));
    return *s;
  }

  [[noreturn]] void missing(const Table& t, const std::string& key, const std::string& what) const {
    throw Error(at(t.node) + t.name + " " + key + " is required (" + what + ")");
  }

  // An array of numbers, each checked by `ok`; nullopt when absent.
  template <class Pred>
  std::optional<std::vector<double>> numbers(const Table& t, const std::string& key, Pred ok,
                                             const std::string& rule) const {
    const toml::node* n = t.node->get(key);
    if (!n) return std::nullopt;
    if (!n->is_array()) fail(t, key, key + " = " + show(*n) + " must be an array of numbers");
    const toml::array& a = *n->as_array();
    if (a.empty()) fail(t, key, key + " = [] must not be empty");
    std::vector<double> out;
    for (std::size_t i = 0; i < a.size(); ++i) {
      const toml::node& e = *a.get(i);
      const std::string item = t.name + " " + key + "[" + std::to_string(i) + "] = ";
      if (!e.is_number() || !e.value<double>())
        throw Error(at(&e) + item + show(e) + " must be a number");
      const double v = *e.value<double>();
      if (!ok(v)) throw Error(at(&e) + item + format_value(v) + " must be " + rule);
      out.push_back(v);
    }
    return out;
  }

  // The array of tables `key` ([[parent.key]]); empty when absent.
  std::vector<Table> tables(const Table& parent, const std::string& key,
                            const std::string& name) const {
    std::vector<Table> out;
    const toml::node* n = parent.node->get(key);
    if (!n) return out;
    if (!n->is_array_of_tables())
      throw Error(at(n) + parent.name + " " + key + " = " + show(*n) +
                  " must be an array of tables ([[" + name + "]])");
    const toml::array& a = *n->as_array();
    for (std::size_t i = 0; i < a.size(); ++i)
      out.push_back(Table{a.get(i)->as_table(), "[[" + name + "]] #" + std::to_string(i + 1)});
    return out;
  }

 private:
  std::string src_;
};

bool positive_finite(double x) { return x > 0.0 && std::isfinite(x); }

std::string resolve(const std::string& base_dir, const std::string& file) {
  namespace fs = std::filesystem;
  const fs::path p(file);
  if (p.is_absolute() || base_dir.empty()) return p.lexically_normal().string();
  return (fs::path(base_dir) / p).lexically_normal().string();
}

// ---------------------------------------------------------------- [specimen]

SpecimenSpec read_specimen(const Reader& r, const Table& t, const std::string& base_dir) {
  SpecimenSpec s;
  if (!t.node)
    throw Error(r.source() + ": [specimen] table is required (kind = \"cubic\" | \"random\")");
  const std::string kind = r.choice(t, "kind", {"cubic", "random"}, true, "the specimen generator");
  s.kind = kind == "cubic" ? SpecimenSpec::Kind::cubic : SpecimenSpec::Kind::random;

  const std::vector<std::string> common{"kind",     "file",          "diameter_m",
                                        "height_m", "density_kg_m3", "phases"};
  const std::vector<std::string> cubic_keys{"radius_m", "area", "mass_basis"};
  const std::vector<std::string> random_keys{"particles",
                                             "diameter_min_m",
                                             "diameter_max_m",
                                             "radius_min_m",
                                             "radius_max_m",
                                             "seed",
                                             "seeds",
                                             "packing_fraction",
                                             "max_overlap_fraction",
                                             "expansion_stages",
                                             "max_relaxation_iterations",
                                             "max_placement_attempts"};
  std::vector<std::string> known = common, used = common;
  known.insert(known.end(), cubic_keys.begin(), cubic_keys.end());
  known.insert(known.end(), random_keys.begin(), random_keys.end());
  const auto& own = s.kind == SpecimenSpec::Kind::cubic ? cubic_keys : random_keys;
  used.insert(used.end(), own.begin(), own.end());
  r.check_keys(t, known, used, "kind = \"" + kind + "\"");

  s.file = r.nonempty_string(t, "file");
  if (!s.file.empty()) s.file_path = resolve(base_dir, s.file);

  if (s.kind == SpecimenSpec::Kind::cubic) {
    CubicArrayOptions& c = s.cubic;
    c.diameter_m = r.positive(t, "diameter_m", c.diameter_m);
    c.height_m = r.positive(t, "height_m", c.height_m);
    c.density_kg_m3 = r.positive(t, "density_kg_m3", c.density_kg_m3);
    c.radius_m = r.positive(t, "radius_m", c.radius_m);
    c.area = r.choice(t, "area", {"circle", "square"}, false, "contact area") == "circle"
                 ? CubicArrayOptions::ContactArea::circle
                 : CubicArrayOptions::ContactArea::square;
    c.mass_basis = r.choice(t, "mass_basis", {"sphere", "cell"}, false, "particle mass") == "sphere"
                       ? CubicArrayOptions::MassBasis::sphere
                       : CubicArrayOptions::MassBasis::cell;
    if (c.height_m < 2.0 * c.radius_m)
      r.fail(t, "height_m",
             "height_m = " + format_value(c.height_m) + " must be at least 2 radius_m = " +
                 format_value(2.0 * c.radius_m) + " (one layer of spheres)");
    if (c.diameter_m < 2.0 * c.radius_m)
      r.fail(t, "diameter_m",
             "diameter_m = " + format_value(c.diameter_m) +
                 " must be at least 2 radius_m = " + format_value(2.0 * c.radius_m));
    try {
      c.validate();
    } catch (const Error& e) {
      throw Error(r.at(t.node) + t.name + " " + e.what());
    }
  } else {
    RandomPackingOptions& p = s.random;
    p.diameter_m = r.positive(t, "diameter_m", p.diameter_m);
    p.height_m = r.positive(t, "height_m", p.height_m);
    p.density_kg_m3 = r.positive(t, "density_kg_m3", p.density_kg_m3);
    p.particles = static_cast<int>(r.integer(t, "particles", p.particles, 1, 10000000));
    const bool by_diameter = t.node->get("diameter_min_m") || t.node->get("diameter_max_m");
    const bool by_radius = t.node->get("radius_min_m") || t.node->get("radius_max_m");
    if (by_diameter && by_radius)
      r.fail(t, t.node->get("radius_min_m") ? "radius_min_m" : "radius_max_m",
             "gives both diameters (diameter_min_m, diameter_max_m) and radii (radius_min_m, "
             "radius_max_m); give one pair");
    std::string lo_key = "diameter_min_m", hi_key = "diameter_max_m";
    if (by_radius) {
      lo_key = "radius_min_m";
      hi_key = "radius_max_m";
      p.diameter_min_m = 2.0 * r.positive(t, lo_key, p.diameter_min_m / 2.0);
      p.diameter_max_m = 2.0 * r.positive(t, hi_key, p.diameter_max_m / 2.0);
    } else {
      p.diameter_min_m = r.positive(t, lo_key, p.diameter_min_m);
      p.diameter_max_m = r.positive(t, hi_key, p.diameter_max_m);
    }
    if (p.diameter_min_m > p.diameter_max_m)
      r.fail(t, lo_key,
             lo_key + " = " + format_value(by_radius ? p.diameter_min_m / 2 : p.diameter_min_m) +
                 " must not exceed " + hi_key + " = " +
                 format_value(by_radius ? p.diameter_max_m / 2 : p.diameter_max_m));
    p.seed = static_cast<unsigned>(
        r.integer(t, "seed", p.seed, 0, std::numeric_limits<unsigned>::max()));
    if (const toml::node* n = t.node->get("seeds")) {
      // An ensemble: the same test on one specimen per seed (scenario.hpp).
      if (t.node->get("seed"))
        r.fail(t, "seeds",
               "gives both seed and seeds = " + Reader::show(*n) + "; give one of them");
      if (!s.file.empty())
        r.fail(t, "seeds",
               "seeds = " + Reader::show(*n) + " is not used with file = \"" + s.file +
                   "\" (a specimen read from a file has no seed); remove one of them");
      if (!n->is_array() || n->as_array()->empty())
        r.fail(t, "seeds",
               "seeds = " + Reader::show(*n) + " must be a non-empty array of integers");
      const toml::array& a = *n->as_array();
      for (std::size_t i = 0; i < a.size(); ++i) {
        const toml::node& e = *a.get(i);
        const std::string item = t.name + " seeds[" + std::to_string(i) + "] = " + Reader::show(e);
        if (!e.is_integer()) throw Error(r.at(&e) + item + " must be an integer");
        const std::int64_t v = *e.value<std::int64_t>();
        if (v < 0 || v > static_cast<std::int64_t>(std::numeric_limits<unsigned>::max()))
          throw Error(r.at(&e) + item + " must be an integer in [0, " +
                      std::to_string(std::numeric_limits<unsigned>::max()) + "]");
        if (std::find(s.seeds.begin(), s.seeds.end(), static_cast<unsigned>(v)) != s.seeds.end())
          throw Error(r.at(&e) + item +
                      " repeats an earlier seed; each specimen seed may be given once");
        s.seeds.push_back(static_cast<unsigned>(v));
      }
      p.seed = s.seeds.front();
    }
    p.packing_fraction = r.number(
        t, "packing_fraction", p.packing_fraction, [](double x) { return x > 0.0 && x <= 0.64; },
        "in (0, 0.64]");
    p.max_overlap_fraction = r.number(
        t, "max_overlap_fraction", p.max_overlap_fraction,
        [](double x) { return x > 0.0 && x < 0.5; }, "in (0, 0.5)");
    p.expansion_stages =
        static_cast<int>(r.integer(t, "expansion_stages", p.expansion_stages, 1, 1000));
    // The packing's iteration caps, which its failure messages advise raising.
    p.max_relaxation_iterations = static_cast<int>(
        r.integer(t, "max_relaxation_iterations", p.max_relaxation_iterations, 1, 1000000000));
    p.max_placement_attempts = static_cast<int>(
        r.integer(t, "max_placement_attempts", p.max_placement_attempts, 1, 1000000000));
    try {
      p.validate();
    } catch (const Error& e) {
      throw Error(r.at(t.node) + t.name + " " + e.what());
    }
  }

  // [[specimen.phases]]
  double total = 0.0;
  const auto phases = r.tables(t, "phases", "specimen.phases");
  for (std::size_t i = 0; i < phases.size(); ++i) {
    const Table& pt = phases[i];
    r.check_keys(pt, {"name", "volume_fraction", "seed"});
    PhaseSpec ph;
    ph.name = r.nonempty_string(pt, "name");
    if (ph.name.empty()) r.missing(pt, "name", "the phase's name, used by [[material.pairs]]");
    if (ph.name == "mastic")
      r.fail(pt, "name",
             "name = \"mastic\" is the matrix phase (phase 0, the particles no phase takes); "
             "give the other phases other names");
    for (const auto& other : s.phases)
      if (other.name == ph.name)
        r.fail(pt, "name",
               "name = \"" + ph.name + "\" is used by an earlier phase; names must be unique");
    if (!pt.node->get("volume_fraction"))
      r.missing(pt, "volume_fraction", "the phase's share of the specimen volume, in (0, 1)");
    ph.volume_fraction = r.number(
        pt, "volume_fraction", 0.0, [](double x) { return x > 0.0 && x < 1.0; }, "in (0, 1)");
    if (ph.name.find_first_of(" \t\r\n") != std::string::npos)
      r.fail(pt, "name",
             "name = \"" + ph.name +
                 "\" must not contain whitespace (specimen files store it as one word)");
    // One shuffled particle list serves every phase, so the phases share one seed.
    const unsigned first = s.phases.empty() ? 1u : s.phases.front().seed;
    ph.seed = static_cast<unsigned>(
        r.integer(pt, "seed", first, 0, std::numeric_limits<unsigned>::max()));
    if (!s.phases.empty() && ph.seed != first)
      r.fail(pt, "seed",
             "seed = " + std::to_string(ph.seed) + " must equal the first phase's seed = " +
                 std::to_string(first) + " (the phases are drawn from one shuffled particle list)");
    total += ph.volume_fraction;
    if (!(total < 1.0))
      r.fail(pt, "volume_fraction",
             "volume_fraction = " + format_value(ph.volume_fraction) +
                 " brings the phases' total to " + format_value(total) +
                 "; it must stay below 1 (the rest is \"mastic\")");
    s.phases.push_back(ph);
  }
  return s;
}

// ---------------------------------------------------------------- [material]

// Reads file, tangential_file, delta, alpha of a [material] or [[material.pairs]] table.
// delta/alpha absent: the material file's [dem] values, else `inherit` (with its sources).
ContactLawSpec read_law(const Reader& r, const Table& t, const std::string& base_dir,
                        const ContactLawSpec* inherit) {
  ContactLawSpec law;
  law.normal.file = r.nonempty_string(t, "file");
  if (law.normal.file.empty())
    r.missing(t, "file", "a material file, relative to the scenario's directory");
  law.normal.path = resolve(base_dir, law.normal.file);
  const std::string tf = r.nonempty_string(t, "tangential_file");
  if (!tf.empty()) {
    law.tangential = MaterialRef{tf, resolve(base_dir, tf), std::nullopt};
    if (t.node->get("alpha"))
      r.fail(t, "alpha",
             "alpha = " + Reader::show(*t.node->get("alpha")) +
                 " is not used with tangential_file (Model I: the tangential law is its own); "
                 "remove one of them");
  }
  if (t.node->get("delta")) {
    law.delta = r.positive(t, "delta", 1.0);
    law.delta_source = "scenario";
  } else if (inherit) {
    law.delta = inherit->delta;
    law.delta_source = "inherited";
  }
  if (t.node->get("alpha")) {
    law.alpha = r.positive(t, "alpha", 1.0);
    law.alpha_source = "scenario";
  } else if (inherit) {
    law.alpha = inherit->alpha;
    law.alpha_source = "inherited";
  }
  // Coulomb friction of these bonds: each table its own (not inherited, so a pair can be
  // frictionless).
  if (t.node->get("friction_mu"))
    law.friction_mu = r.number(
        t, "friction_mu", 0.0, [](double x) { return x >= 0.0 && std::isfinite(x); },
        "non-negative and finite (a Coulomb coefficient)");
  if (t.node->get("slip_time_s")) {
    if (!law.friction_mu)
      r.fail(t, "slip_time_s",
             "slip_time_s = " + Reader::show(*t.node->get("slip_time_s")) +
                 " is set but friction_mu is not: the slip time only acts with friction");
    law.slip_time_s = r.positive(t, "slip_time_s", 0.0);
  }
  // The flow-memory extension: each table its own (not inherited), like friction.
  if (t.node->get("memory_strain")) law.memory_strain = r.positive(t, "memory_strain", 0.0);
  return law;
}

MaterialSpec read_material(const Reader& r, const Table& t, const std::string& base_dir,
                           const std::vector<std::string>& phase_names) {
  if (!t.node)
    throw Error(r.source() + ": [material] table is required (file = \"<material>.toml\")");
  r.check_keys(t, {"file", "delta", "alpha", "tangential_file", "friction_mu", "slip_time_s",
                   "memory_strain", "pairs"});
  MaterialSpec m;
  m.law = read_law(r, t, base_dir, nullptr);
  const auto pairs = r.tables(t, "pairs", "material.pairs");
  for (const Table& pt : pairs) {
    r.check_keys(pt, {"phase_a", "phase_b", "file", "delta", "alpha", "tangential_file",
                      "friction_mu", "slip_time_s", "memory_strain"});
    PairSpec p;
    for (const char* key : {"phase_a", "phase_b"}) {
      const std::string name = r.nonempty_string(pt, key);
      if (name.empty()) r.missing(pt, key, "a phase name: " + join(phase_names, " | "));
      if (std::find(phase_names.begin(), phase_names.end(), name) == phase_names.end())
        r.fail(pt, key,
               std::string(key) + " = \"" + name + "\" must name a phase of the specimen (" +
                   join(phase_names, ", ") + ")");
      (std::string(key) == "phase_a" ? p.phase_a : p.phase_b) = name;
    }
    for (const auto& q : m.pairs)
      if ((q.phase_a == p.phase_a && q.phase_b == p.phase_b) ||
          (q.phase_a == p.phase_b && q.phase_b == p.phase_a))
        r.fail(pt, "phase_b",
               "phase_a = \"" + p.phase_a + "\", phase_b = \"" + p.phase_b +
                   "\" repeats an earlier pair; each phase pair may be given once");
    p.law = read_law(r, pt, base_dir, &m.law);
    m.pairs.push_back(p);
  }
  return m;
}

// ---------------------------------------------------------------- [test]

// The mscr keys of [test] (scenario.hpp): the protocol, its ramp and the curve's sampling.
void read_mscr(const Reader& r, const Table& t, TestSpec& s) {
  MscrProtocol& p = s.mscr;
  if (auto st = r.numbers(t, "stresses_Pa", positive_finite, "positive and finite (Pa)")) {
    const toml::array& a = *t.node->get("stresses_Pa")->as_array();
    for (std::size_t i = 0; i < st->size(); ++i)
      for (std::size_t k = 0; k < i; ++k)
        if ((*st)[i] == (*st)[k])
          throw Error(r.at(a.get(i)) + t.name + " stresses_Pa[" + std::to_string(i) +
                      "] = " + format_value((*st)[i]) + " repeats stresses_Pa[" +
                      std::to_string(k) + "] (each stress is evaluated once)");
    p.stresses_Pa = *st;
  }
  p.cycles = static_cast<int>(r.integer(t, "cycles", p.cycles, 1, 100000));
  p.conditioning_cycles =
      static_cast<int>(r.integer(t, "conditioning_cycles", p.conditioning_cycles, 0, 100000));
  p.creep_s = r.positive(t, "creep_s", p.creep_s);
  p.recovery_s = r.positive(t, "recovery_s", p.recovery_s);
  const double shorter = std::min(p.creep_s, p.recovery_s);
  s.ramp_s = r.number(
      t, "ramp_s", s.ramp_s, [&](double x) { return x > 0.0 && x < shorter; },
      "positive and below creep_s = " + format_value(p.creep_s) +
          " and recovery_s = " + format_value(p.recovery_s) +
          " (each pulse reaches its plateau before it is removed, and is removed before the next)");
  s.samples_per_phase =
      static_cast<int>(r.integer(t, "samples_per_phase", s.samples_per_phase, 2, 10000));
  const int total = p.total_cycles();
  if (total > 100000)
    r.fail(t, t.node->get("cycles") ? "cycles" : "stresses_Pa",
           "gives " + std::to_string(total) + " cycles in all (conditioning_cycles + cycles x " +
               std::to_string(p.stresses_Pa.size()) + " stresses); at most 100000");
  const std::string mode = r.choice(t, "mode", {"torsion", "axial"}, false, "plate motion");
  if (mode != "torsion")
    r.fail(t, "mode",
           "mode = \"" + mode +
               "\" is not supported with kind = \"mscr\": the MSCR test (AASHTO T 350) is a shear "
               "test; use mode = \"torsion\" (the default)");
  s.mode = PlateMode::torsion;
}

TestSpec read_test(const Reader& r, const Table& t) {
  if (!t.node)
    throw Error(
        r.source() +
        ": [test] table is required (kind = \"dsr\" | \"uniaxial\" | \"creep\" | \"relaxation\" | "
        "\"mscr\")");
  TestSpec s;
  const std::string kind =
      r.choice(t, "kind", {"dsr", "uniaxial", "creep", "relaxation", "mscr"}, true, "the test");
  const std::vector<std::string> known{"kind",
                                       "temp_C",
                                       "freq_Hz",
                                       "strain",
                                       "cycles",
                                       "ramp_cycles",
                                       "samples_per_cycle",
                                       "stress_Pa",
                                       "duration_s",
                                       "output_times_s",
                                       "mode",
                                       "temperatures_C",
                                       "stresses_Pa",
                                       "creep_s",
                                       "recovery_s",
                                       "conditioning_cycles",
                                       "ramp_s",
                                       "samples_per_phase"};
  std::vector<std::string> used{"kind", "temp_C", "temperatures_C"};
  if (kind == "dsr" || kind == "uniaxial") {
    s.kind = kind == "dsr" ? TestKind::dsr : TestKind::uniaxial;
    s.mode = kind == "dsr" ? PlateMode::torsion : PlateMode::axial;
    used.insert(used.end(), {"freq_Hz", "strain", "cycles", "ramp_cycles", "samples_per_cycle"});
  } else if (kind == "creep") {
    s.kind = TestKind::creep;
    used.insert(used.end(), {"stress_Pa", "duration_s", "output_times_s", "mode"});
  } else if (kind == "mscr") {
    s.kind = TestKind::mscr;
    used.insert(used.end(), {"stresses_Pa", "cycles", "creep_s", "recovery_s",
                             "conditioning_cycles", "ramp_s", "samples_per_phase", "mode"});
  } else {
    s.kind = TestKind::relaxation;
    used.insert(used.end(), {"strain", "duration_s", "output_times_s", "mode"});
  }
  r.check_keys(t, known, used, "kind = \"" + kind + "\"");

  if (const auto T = r.number(t, "temp_C")) {
    if (!std::isfinite(*T) || !(*T > -kZeroCelsius_K))
      r.fail(t, "temp_C",
             "temp_C = " + format_value(*T) + " must be finite and above -273.15 (absolute zero)");
    s.temp_C = *T;
  }
  // Several test temperatures: work items per temperature (instead of one temp_C).
  const auto above_zero = [](double x) { return std::isfinite(x) && x > -kZeroCelsius_K; };
  if (auto Ts =
          r.numbers(t, "temperatures_C", above_zero, "finite and above -273.15 (absolute zero)")) {
    if (s.temp_C)
      r.fail(t, "temperatures_C",
             "gives both temp_C and temperatures_C: give one test temperature (temp_C) or a list "
             "of them (temperatures_C), not both");
    const toml::array& a = *t.node->get("temperatures_C")->as_array();
    for (std::size_t i = 0; i < Ts->size(); ++i)
      for (std::size_t k = 0; k < i; ++k)
        if ((*Ts)[i] == (*Ts)[k])
          throw Error(r.at(a.get(i)) + t.name + " temperatures_C[" + std::to_string(i) +
                      "] = " + format_value((*Ts)[i]) + " repeats temperatures_C[" +
                      std::to_string(k) + "]");
    s.temperatures_C = *Ts;
    s.temp_C = Ts->front();
  }
  s.strain = r.number(
      t, "strain", s.strain, [](double x) { return x > 0.0 && x <= 0.1; },
      "in (0, 0.1] (a small-strain model)");
  if (s.kind == TestKind::mscr) {
    read_mscr(r, t, s);
  } else if (s.kind == TestKind::dsr || s.kind == TestKind::uniaxial) {
    auto f = r.numbers(t, "freq_Hz", positive_finite, "positive and finite (Hz)");
    if (!f) r.missing(t, "freq_Hz", "an array of frequencies in Hz, e.g. freq_Hz = [1.0, 10.0]");
    s.freq_Hz = *f;
    s.cycles = static_cast<int>(r.integer(t, "cycles", s.cycles, 1, 100000));
    s.ramp_cycles = static_cast<int>(r.integer(t, "ramp_cycles", s.ramp_cycles, 0, 100000));
    s.samples_per_cycle =
        static_cast<int>(r.integer(t, "samples_per_cycle", s.samples_per_cycle, 8, 1000000));
  } else {
    if (s.kind == TestKind::creep) {
      if (!t.node->get("stress_Pa")) r.missing(t, "stress_Pa", "the constant stress held, Pa");
      s.stress_Pa = r.positive(t, "stress_Pa", 0.0);
    }
    if (!t.node->get("duration_s")) r.missing(t, "duration_s", "how long the load is held, s");
    s.duration_s = r.positive(t, "duration_s", 0.0);
    s.mode = r.choice(t, "mode", {"torsion", "axial"}, false, "plate motion") == "torsion"
                 ? PlateMode::torsion
                 : PlateMode::axial;
    if (auto times = r.numbers(t, "output_times_s", positive_finite, "positive and finite (s)")) {
      const toml::array& a = *t.node->get("output_times_s")->as_array();
      for (std::size_t i = 0; i < times->size(); ++i) {
        const std::string item =
            t.name + " output_times_s[" + std::to_string(i) + "] = " + format_value((*times)[i]);
        if (i > 0 && !((*times)[i] > (*times)[i - 1]))
          throw Error(r.at(a.get(i)) + item + " must be greater than output_times_s[" +
                      std::to_string(i - 1) + "] = " + format_value((*times)[i - 1]) +
                      " (increasing times)");
        if ((*times)[i] > *s.duration_s)
          throw Error(r.at(a.get(i)) + item +
                      " must not exceed duration_s = " + format_value(*s.duration_s));
      }
      s.output_times_s = *times;
      s.output_times_default = false;
    } else {
      s.output_times_s = default_output_times(*s.duration_s);
    }
  }
  return s;
}

// ---------------------------------------------------------------- [plates], [integrator], [output]

PlatesSpec read_plates(const Reader& r, const Table& t) {
  PlatesSpec p;
  if (!t.node) return p;
  const std::string contact =
      r.choice(t, "contact", {"rigid", "elastic"}, false, "particle-plate contacts");
  const std::vector<std::string> known{"contact", "wall_E_Pa", "wall_delta", "wall_alpha"};
  if (contact == "rigid") {
    r.check_keys(t, known, {"contact"}, "contact = \"rigid\"");
    return p;
  }
  r.check_keys(t, known);
  p.contact = PlateBonding::elastic;
  if (!t.node->get("wall_E_Pa"))
    r.missing(t, "wall_E_Pa", "the modulus of the elastic wall law with contact = \"elastic\", Pa");
  p.wall_E_Pa = r.positive(t, "wall_E_Pa", 0.0);
  p.wall_delta = r.positive(t, "wall_delta", p.wall_delta);
  p.wall_alpha = r.positive(t, "wall_alpha", p.wall_alpha);
  return p;
}

// A number satisfying `ok` (described by `rule`), or the string "auto" (then `is_auto` is set and
// `fallback` returned).
template <class Pred>
double number_or_auto(const Reader& r, const Table& t, const std::string& key, double fallback,
                      Pred ok, const std::string& rule, bool& is_auto) {
  const toml::node* n = t.node->get(key);
  is_auto = false;
  if (n && n->is_string()) {
    if (*n->value<std::string>() != "auto")
      r.fail(t, key, key + " = " + Reader::show(*n) + " must be \"auto\" or a number " + rule);
    is_auto = true;
    return fallback;
  }
  return r.number(t, key, fallback, ok, rule);
}

}  // namespace

AccuracyTarget IntegratorSpec::accuracy(bool history) const {
  AccuracyTarget a;
  if (!history) a.phase_deg = accuracy_deg;
  a.rel = accuracy_rel;
  return a;
}

namespace {

IntegratorSpec read_integrator(const Reader& r, const Table& t, const TestSpec& test) {
  IntegratorSpec s;
  // Creep and relaxation start with a step load that leaves the lightly damped inertial modes
  // ringing; BDF above order 2 is unstable for them (docs/DESIGN.md section 2; measured: order 5
  // takes steps of 4e-8 s after the ramp, order 2 finishes the 1e4 s creep case in ~2000 steps).
  const bool history = is_history_test(test.kind);
  if (history) s.max_order = 2;
  if (!t.node) return s;
  const std::string kind =
      r.choice(t, "kind", {"cvode", "explicit", "frequency"}, false, "the integrator");
  const std::vector<std::string> known{"kind",       "rtol",          "inertia",
                                       "mass_scale", "linear_solver", "max_order",
                                       "safety",     "accuracy_deg",  "accuracy_rel"};
  std::vector<std::string> used{"kind", "inertia", "mass_scale"};
  if (kind == "cvode") {
    s.kind = IntegratorKind::cvode;
    used.insert(used.end(), {"rtol", "linear_solver", "max_order"});
  } else if (kind == "explicit") {
    s.kind = IntegratorKind::explicit_verlet;
    used.push_back("safety");
  } else {
    s.kind = IntegratorKind::frequency;
    used.push_back("linear_solver");
  }
  // The "auto" values and the accuracy they are chosen for (read first: they decide which keys
  // are in use).
  s.rtol = number_or_auto(
      r, t, "rtol", s.rtol, [](double x) { return x > 0.0 && x <= 1e-2; }, "in (0, 1e-2]",
      s.rtol_auto);
  s.mass_scale = number_or_auto(
      r, t, "mass_scale", s.mass_scale, [](double x) { return x > 0.0 && std::isfinite(x); },
      "that is positive and finite", s.mass_scale_auto);
  const bool any_auto = (kind == "cvode" && s.rtol_auto) || s.mass_scale_auto;
  if (any_auto) {
    used.push_back("accuracy_rel");
    if (!history) used.push_back("accuracy_deg");
  }
  std::string why_unused = "kind = \"" + kind + "\"";
  if (!any_auto && (t.node->get("accuracy_deg") || t.node->get("accuracy_rel")))
    why_unused +=
        " without rtol = \"auto\" or mass_scale = \"auto\" (the accuracy is what an "
        "\"auto\" value is chosen for)";
  else if (history && t.node->get("accuracy_deg"))
    why_unused += " and [test] kind = \"" + std::string(test_kind_name(test.kind)) +
                  "\" (a history has no phase; its target is accuracy_rel)";
  r.check_keys(t, known, used, why_unused);
  if (s.mass_scale_auto && kind != "explicit")
    r.fail(t, "mass_scale",
           "mass_scale = \"auto\" (density scaling, chosen for the accuracy target) needs kind = "
           "\"explicit\", not kind = \"" +
               kind + "\" (an implicit or frequency-domain solve gains nothing from it)");
  s.accuracy_deg = r.number(
      t, "accuracy_deg", s.accuracy_deg, [](double x) { return x > 0.0 && x <= 10.0; },
      "a phase error in (0, 10] deg");
  if (history) s.accuracy_rel = 1e-3;
  const auto rel = r.number(t, "accuracy_rel");
  if (rel) {
    if (!(*rel > 0.0 && *rel <= 0.1))
      r.fail(t, "accuracy_rel",
             "accuracy_rel = " + format_value(*rel) + " must be a relative error in (0, 0.1]");
    s.accuracy_rel = *rel;
  }
  s.inertia = r.boolean(t, "inertia", s.inertia);
  if (kind == "frequency") {
    // The preconditioner of the frequency domain's GMRES: CHOLMOD's factor or multigrid.
    s.linear_solver =
        r.choice(t, "linear_solver", {"direct", "amg"}, false, "linear solver") == "amg"
            ? LinearSolverKind::amg
            : LinearSolverKind::condensed;
  } else {
    const std::string ls =
        r.choice(t, "linear_solver", {"klu", "condensed", "direct", "amg"}, false, "linear solver");
    s.linear_solver = ls == "klu"   ? LinearSolverKind::klu
                      : ls == "amg" ? LinearSolverKind::amg
                                    : LinearSolverKind::condensed;
  }
  s.max_order = static_cast<int>(r.integer(t, "max_order", s.max_order, 1, 5));
  s.safety = r.number(
      t, "safety", s.safety, [](double x) { return x > 0.0 && x <= 1.0; }, "in (0, 1]");
  if (s.rtol_auto && kind == "cvode")
    s.rtol = cvode_rtol_for(s.accuracy(history), history ? std::vector<double>{} : test.freq_Hz);
  if (!s.inertia && s.kind != IntegratorKind::frequency)
    r.fail(t, "inertia",
           "inertia = false needs kind = \"frequency\" (a time-domain integrator "
           "needs the particle masses), not kind = \"" +
               kind + "\"");
  if (s.kind == IntegratorKind::frequency && test.kind == TestKind::mscr)
    r.fail(t, "kind",
           "kind = \"frequency\" cannot run [test] kind = \"mscr\": mscr is a time-domain test "
           "(creep and recovery pulses from rest); use \"cvode\" or \"explicit\"");
  if (s.kind == IntegratorKind::frequency && history)
    r.fail(t, "kind",
           "kind = \"frequency\" gives steady oscillation only; it cannot run [test] kind = \"" +
               std::string(test_kind_name(test.kind)) + "\" (use \"cvode\" or \"explicit\")");
  return s;
}

OutputSpec read_output(const Reader& r, const Table& t) {
  OutputSpec o;
  if (!t.node) return o;
  r.check_keys(t, {"vtk", "plots"});
  o.vtk = r.boolean(t, "vtk", o.vtk);
  o.plots = r.boolean(t, "plots", o.plots);
  return o;
}

RunSpec read_run(const Reader& r, const Table& t) {
  RunSpec run;
  if (!t.node) return run;
  r.check_keys(t, {"checkpoint_every_s"});
  run.checkpoint_every_s = r.number(
      t, "checkpoint_every_s", run.checkpoint_every_s,
      [](double x) { return x >= 0.0 && std::isfinite(x); },
      "0 (no checkpoints) or a positive, finite simulated time in s");
  return run;
}

// A run that cannot end: checkpoint_every_s so small that the simulated time holds more than
// kMaxCheckpoints checkpoints (each one writes the whole state: megabytes on the seed 002
// specimen). The simulated time is duration_s (creep, relaxation), or (ramp_cycles + cycles) / f
// at the lowest frequency (dsr, uniaxial), the longest of the run's items.
constexpr double kMaxCheckpoints = 1e5;

void check_checkpoint_count(const Reader& r, const Table& t, const Scenario& s) {
  if (!(s.run.checkpoint_every_s > 0.0)) return;
  double end_s = 0.0;
  if (s.test.duration_s) end_s = *s.test.duration_s;
  if (s.test.kind == TestKind::mscr) end_s = s.test.mscr.duration_s();
  for (double f : s.test.freq_Hz) end_s = std::max(end_s, (s.test.ramp_cycles + s.test.cycles) / f);
  const double n = end_s / s.run.checkpoint_every_s;
  if (n > kMaxCheckpoints)
    r.fail(t, "checkpoint_every_s",
           "checkpoint_every_s = " + format_value(s.run.checkpoint_every_s) + " gives " +
               format_significant(n, 3) + " checkpoints over the " + format_value(end_s) +
               " s of simulated time; at most " + format_significant(kMaxCheckpoints, 3) +
               " (choose checkpoint_every_s >= " + format_value(end_s / kMaxCheckpoints) + " s)");
}

// What friction rules out: a frictional (nonlinear) system has no frequency-domain steady state
// and no constant per-law chain blocks (DemSystem::require_linear).
void check_friction(const Reader& r, const toml::table& root, const Scenario& s) {
  std::string where;  // the first table with friction_mu
  if (s.material.law.friction_mu) where = "material.friction_mu";
  for (std::size_t i = 0; i < s.material.pairs.size() && where.empty(); ++i)
    if (s.material.pairs[i].law.friction_mu)
      where = "material.pairs[" + std::to_string(i) + "].friction_mu";
  if (where.empty()) return;
  const std::string head = r.at(root.at_path(where).node()) + "[material] " + where.substr(9) +
                           " = " + Reader::show(*root.at_path(where).node()) +
                           ": friction makes the system nonlinear, so ";
  const bool dynamic = s.test.kind == TestKind::dsr || s.test.kind == TestKind::uniaxial;
  if (s.integrator.kind == IntegratorKind::frequency)
    throw Error(
        head +
        "[integrator] kind = \"frequency\" (a linear steady state) cannot run it; use kind = "
        "\"cvode\" (linear_solver = \"klu\") or \"explicit\"");
  if (s.integrator.kind == IntegratorKind::cvode &&
      s.integrator.linear_solver != LinearSolverKind::klu)
    throw Error(head + "[integrator] linear_solver = \"" +
                linear_solver_name(s.integrator.linear_solver) +
                "\" (built on constant chain blocks) cannot solve it; use linear_solver = "
                "\"klu\" or kind = \"explicit\"");
  if (s.integrator.mass_scale_auto)
    throw Error(head +
                "[integrator] mass_scale = \"auto\" (chosen by frequency-domain solves, which need "
                "a linear law) cannot be chosen for it; give a number");
  if (dynamic && s.output.vtk)
    throw Error(head +
                "[output] vtk = true cannot be written (the VTK snapshot is the frequency-domain "
                "steady state, which a frictional system does not have); set vtk = false");
}

// What the flow-memory extension rules out: like friction, a nonlinear system (no frequency-domain
// steady state, no constant chain blocks for the condensed solver). mass_scale = "auto" is chosen
// on the bonds' linear law (inertia is a property of the linear dynamics).
void check_memory(const Reader& r, const toml::table& root, const Scenario& s) {
  std::string where;
  if (s.material.law.memory_strain) where = "material.memory_strain";
  for (std::size_t i = 0; i < s.material.pairs.size() && where.empty(); ++i)
    if (s.material.pairs[i].law.memory_strain)
      where = "material.pairs[" + std::to_string(i) + "].memory_strain";
  if (where.empty()) return;
  const std::string head = r.at(root.at_path(where).node()) + "[material] " + where.substr(9) +
                           " = " + Reader::show(*root.at_path(where).node()) +
                           ": the flow-memory bonds make the system nonlinear, so ";
  const bool dynamic = s.test.kind == TestKind::dsr || s.test.kind == TestKind::uniaxial;
  if (s.integrator.kind == IntegratorKind::frequency)
    throw Error(head +
                "[integrator] kind = \"frequency\" (a linear steady state) cannot run it; use "
                "kind = \"cvode\" (linear_solver = \"klu\") or \"explicit\"");
  if (s.integrator.kind == IntegratorKind::cvode &&
      s.integrator.linear_solver != LinearSolverKind::klu)
    throw Error(head + "[integrator] linear_solver = \"" +
                linear_solver_name(s.integrator.linear_solver) +
                "\" (built on constant chain blocks) cannot solve it; use linear_solver = "
                "\"klu\" or kind = \"explicit\"");
  if (dynamic && s.output.vtk)
    throw Error(head +
                "[output] vtk = true cannot be written (the VTK snapshot is the frequency-domain "
                "steady state of a linear system); set vtk = false");
}

// ---------------------------------------------------------------- materials

void load(const Reader& r, const toml::table& root, MaterialRef& ref, const std::string& where) {
  try {
    ref.data = io::read_material_file(ref.path);
  } catch (const Error& e) {
    const toml::node* n = root.at_path(where).node();
    throw Error(r.at(n) + "material file \"" + ref.file + "\" (" + ref.path + "): " + e.what());
  }
}

// delta, alpha from the material's [dem] table where the scenario does not give them.
void fill_from_material(ContactLawSpec& law) {
  const auto& dem = law.normal.data->dem;
  if (law.delta_source != "scenario" && dem && dem->delta) {
    law.delta = *dem->delta;
    law.delta_source = "material";
  }
  if (law.alpha_source != "scenario" && !law.tangential && dem && dem->alpha) {
    law.alpha = *dem->alpha;
    law.alpha_source = "material";
  }
}

void check_temperature(const Reader& r, const toml::table& root, const MaterialRef& ref,
                       std::optional<double> T_C, const std::string& key = "temp_C") {
  try {
    (void)material_at_temperature(*ref.data, T_C, "[test] " + key);
  } catch (const Error& e) {
    const toml::node* n = root.at_path("test." + key).node();
    throw Error(r.at(n) + "material file \"" + ref.file + "\": " + e.what());
  }
}

void load_materials(const Reader& r, const toml::table& root, Scenario& s) {
  ContactLawSpec& main = s.material.law;
  load(r, root, main.normal, "material.file");
  if (main.tangential) load(r, root, *main.tangential, "material.tangential_file");
  fill_from_material(main);
  for (std::size_t i = 0; i < s.material.pairs.size(); ++i) {
    ContactLawSpec& law = s.material.pairs[i].law;
    const std::string base = "material.pairs[" + std::to_string(i) + "].";
    load(r, root, law.normal, base + "file");
    if (law.tangential) load(r, root, *law.tangential, base + "tangential_file");
    // Not given for the pair: its own material file's [dem] values, else those of [material]
    // (now final, the main material's [dem] included).
    if (law.delta_source == "inherited") law.delta = main.delta;
    if (law.alpha_source == "inherited") law.alpha = main.alpha;
    fill_from_material(law);
  }
  // The test temperature defaults to the main material's reference temperature.
  if (!s.test.temp_C && main.normal.data->shift) s.test.temp_C = main.normal.data->shift->Tref_C();
  std::vector<const MaterialRef*> refs{&main.normal};
  if (main.tangential) refs.push_back(&*main.tangential);
  for (const auto& p : s.material.pairs) {
    refs.push_back(&p.law.normal);
    if (p.law.tangential) refs.push_back(&*p.law.tangential);
  }
  for (const MaterialRef* ref : refs) {
    if (s.test.temperatures_C.empty()) check_temperature(r, root, *ref, s.test.temp_C);
    for (std::size_t i = 0; i < s.test.temperatures_C.size(); ++i)
      check_temperature(r, root, *ref, s.test.temperatures_C[i],
                        "temperatures_C[" + std::to_string(i) + "]");
  }
}

}  // namespace

std::vector<double> default_output_times(double duration_s) {
  require_positive_finite("duration_s", duration_s);
  std::vector<double> t(21);
  for (int k = 0; k <= 20; ++k) t[k] = duration_s * std::pow(10.0, -4.0 + 0.2 * k);
  t.back() = duration_s;
  return t;
}

std::vector<std::string> SpecimenSpec::phase_names() const {
  std::vector<std::string> names{"mastic"};
  for (const auto& p : phases) names.push_back(p.name);
  return names;
}

const char* specimen_kind_name(SpecimenSpec::Kind k) {
  return k == SpecimenSpec::Kind::cubic ? "cubic" : "random";
}
const char* test_kind_name(TestKind k) {
  switch (k) {
    case TestKind::dsr:
      return "dsr";
    case TestKind::uniaxial:
      return "uniaxial";
    case TestKind::creep:
      return "creep";
    case TestKind::relaxation:
      return "relaxation";
    case TestKind::mscr:
      return "mscr";
  }
  return "?";
}

bool is_history_test(TestKind k) {
  return k == TestKind::creep || k == TestKind::relaxation || k == TestKind::mscr;
}
const char* plate_mode_name(PlateMode m) { return m == PlateMode::torsion ? "torsion" : "axial"; }
const char* plate_bonding_name(PlateBonding b) {
  return b == PlateBonding::rigid ? "rigid" : "elastic";
}
const char* integrator_kind_name(IntegratorKind k) {
  switch (k) {
    case IntegratorKind::cvode:
      return "cvode";
    case IntegratorKind::explicit_verlet:
      return "explicit";
    case IntegratorKind::frequency:
      return "frequency";
  }
  return "?";
}
const char* linear_solver_name(LinearSolverKind k) {
  return k == LinearSolverKind::klu ? "klu" : k == LinearSolverKind::amg ? "amg" : "condensed";
}

Scenario parse_scenario(std::string_view text, const std::string& source,
                        const std::string& base_dir, const ScenarioReadOptions& options) {
  toml::table root;
  try {
    root = toml::parse(text, source);
  } catch (const toml::parse_error& e) {
    throw Error(source + ":" + std::to_string(e.source().begin.line) + ":" +
                std::to_string(e.source().begin.column) +
                ": TOML syntax: " + std::string(e.description()));
  }
  const Reader r(source);
  const std::vector<std::string> tables{"specimen",   "material", "test", "plates",
                                        "integrator", "output",   "run"};
  for (auto&& [k, v] : root) {
    const std::string key(k.str());
    if (key == "description") {
      if (!v.is_string())
        throw Error(r.at(&v) + "description = " + Reader::show(v) + " must be a string");
      continue;
    }
    if (std::find(tables.begin(), tables.end(), key) == tables.end())
      throw Error(r.at(&v) + "unknown " +
                  (v.is_table() ? "table [" + key + "]" : "top-level key '" + key + "'") +
                  " (allowed: [" + join(tables, "], [") + "], description)");
  }
  const Table top{&root, "top level:"};

  Scenario s;
  s.source = source;
  s.base_dir = base_dir;
  s.specimen = read_specimen(r, r.table(top, "specimen", "[specimen]"), base_dir);
  s.material =
      read_material(r, r.table(top, "material", "[material]"), base_dir, s.specimen.phase_names());
  s.test = read_test(r, r.table(top, "test", "[test]"));
  s.plates = read_plates(r, r.table(top, "plates", "[plates]"));
  s.integrator = read_integrator(r, r.table(top, "integrator", "[integrator]"), s.test);
  if (s.test.kind == TestKind::mscr && !s.specimen.seeds.empty()) {
    const toml::node* n = root.at_path("specimen.seeds").node();
    throw Error(r.at(n) + "[specimen] seeds = " + Reader::show(*n) +
                " (an ensemble) is not supported with [test] kind = \"mscr\" yet; give one seed "
                "(seed = ...) per scenario");
  }
  s.output = read_output(r, r.table(top, "output", "[output]"));
  s.run = read_run(r, r.table(top, "run", "[run]"));
  check_checkpoint_count(r, r.table(top, "run", "[run]"), s);
  check_friction(r, root, s);
  check_memory(r, root, s);
  if (options.load_materials) load_materials(r, root, s);
  return s;
}

Scenario read_scenario(const std::string& path, const ScenarioReadOptions& options) {
  const std::string text = io::read_text_file(path);
  std::string dir = std::filesystem::path(path).parent_path().string();
  if (dir.empty()) dir = ".";
  return parse_scenario(text, path, dir, options);
}

}  // namespace vedem
