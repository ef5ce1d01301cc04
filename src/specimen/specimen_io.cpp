#include "vedem/specimen/specimen_io.hpp"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>
#include <string_view>
#include <vector>

#include "vedem/core/error.hpp"
#include "vedem/core/format.hpp"
#include "vedem/core/text_encoding.hpp"

namespace vedem {

namespace {

constexpr const char* kHeader = "# vedem specimen 1";
constexpr const char* kHeaderPrefix = "# vedem specimen ";

// ---------------------------------------------------------------------------------------------
// Writing

// A FILE* on `path`.tmp that is renamed onto `path` by commit() and removed otherwise.
class TempFile {
 public:
  explicit TempFile(const std::string& path) : path_(path), temp_(path + ".tmp") {
    file_ = std::fopen(temp_.c_str(), "w");
    if (!file_) throw Error("cannot open '" + temp_ + "' for writing: " + std::strerror(errno));
  }
  TempFile(const TempFile&) = delete;
  TempFile& operator=(const TempFile&) = delete;
  ~TempFile() {
    if (file_) std::fclose(file_);
    if (!committed_) std::remove(temp_.c_str());
  }
  std::FILE* get() const { return file_; }
  void commit() {
    const bool write_error = std::ferror(file_) != 0;
    const bool close_error = std::fclose(file_) != 0;
    file_ = nullptr;
    if (write_error || close_error) throw Error("error writing '" + temp_ + "'");
    if (std::rename(temp_.c_str(), path_.c_str()) != 0)
      throw Error("cannot rename '" + temp_ + "' to '" + path_ + "': " + std::strerror(errno));
    committed_ = true;
  }

 private:
  std::string path_, temp_;
  std::FILE* file_ = nullptr;
  bool committed_ = false;
};

void require_token(const std::string& label, const std::string& text, bool allow_empty) {
  if (text.empty() && !allow_empty) throw Error(label + " is empty");
  for (char c : text)
    if (c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '#')
      throw Error(label + " = \"" + text + "\" must not contain whitespace or '#'");
}

std::string item(const char* what, std::size_t k, const char* field) {
  return std::string(what) + "[" + std::to_string(k) + "]." + field;
}

void check_for_writing(const Specimen& spec) {
  require_token("kind", spec.kind, true);
  require_finite("diameter_m", spec.diameter_m);
  require_finite("height_m", spec.height_m);
  for (std::size_t p = 0; p < spec.phase_names.size(); ++p)
    require_token("phase_names[" + std::to_string(p) + "]", spec.phase_names[p], false);
  const int n = static_cast<int>(spec.particles.size());
  const int phases = static_cast<int>(spec.phase_names.size());
  for (std::size_t k = 0; k < spec.particles.size(); ++k) {
    const Particle& p = spec.particles[k];
    for (int d = 0; d < 3; ++d) require_finite(item("particles", k, "x_m"), p.x_m[d]);
    require_finite(item("particles", k, "radius_m"), p.radius_m);
    require_finite(item("particles", k, "mass_kg"), p.mass_kg);
    for (double v : p.inertia_kg_m2) require_finite(item("particles", k, "inertia_kg_m2"), v);
    if (p.phase < 0 || p.phase >= phases)
      throw Error(item("particles", k, "phase") + " = " + std::to_string(p.phase) +
                  " must index phase_names (size " + std::to_string(phases) + ")");
  }
  for (std::size_t k = 0; k < spec.bonds.size(); ++k) {
    const Bond& b = spec.bonds[k];
    if (!(0 <= b.i && b.i < b.j && b.j < n))
      throw Error("bonds[" + std::to_string(k) + "] = (" + std::to_string(b.i) + ", " +
                  std::to_string(b.j) + ") must satisfy 0 <= i < j < " + std::to_string(n));
    for (int d = 0; d < 3; ++d) require_finite(item("bonds", k, "point_m"), b.point_m[d]);
    for (int d = 0; d < 3; ++d) require_finite(item("bonds", k, "normal"), b.normal[d]);
    require_finite(item("bonds", k, "area_m2"), b.area_m2);
    require_finite(item("bonds", k, "length_m"), b.length_m);
  }
  for (std::size_t k = 0; k < spec.plate_contacts.size(); ++k) {
    const PlateContact& c = spec.plate_contacts[k];
    if (c.particle < 0 || c.particle >= n)
      throw Error(item("plate_contacts", k, "particle") + " = " + std::to_string(c.particle) +
                  " must be in [0, " + std::to_string(n) + ")");
    if (c.plate != Plate::bottom && c.plate != Plate::top)
      throw Error(item("plate_contacts", k, "plate") + " = " +
                  std::to_string(static_cast<int>(c.plate)) + " must be bottom or top");
    for (int d = 0; d < 3; ++d) require_finite(item("plate_contacts", k, "point_m"), c.point_m[d]);
    require_finite(item("plate_contacts", k, "area_m2"), c.area_m2);
    require_finite(item("plate_contacts", k, "length_m"), c.length_m);
  }
}

// ---------------------------------------------------------------------------------------------
// Reading

class LineReader {
 public:
  explicit LineReader(const std::string& path) : path_(path), in_(path) {
    if (!in_) throw Error("cannot open '" + path + "' for reading: " + std::strerror(errno));
  }

  // Reads the first line, which must be the header of version 1.
  void header() {
    if (!read_raw()) fail("the header '" + std::string(kHeader) + "'");
    if (text_ == kHeader) return;
    if (text_.rfind(kHeaderPrefix, 0) == 0)
      fail("version 1 in the header '" + std::string(kHeader) + "' (this reader knows version 1)");
    fail("the header '" + std::string(kHeader) + "'");
  }

  // Advances to the next line that is neither blank nor a comment and splits it into tokens.
  // Returns false at end of file.
  bool next() {
    while (read_raw()) {
      split();
      if (!tokens_.empty() && tokens_[0][0] != '#') return true;
    }
    tokens_.clear();
    return false;
  }

  // Next record, which must exist; `what` describes it for the error message.
  void expect_record(const std::string& what) {
    if (!next()) fail_eof(what);
  }

  // Reads "<keyword> <value>" and returns the value token ("" when allow_missing and absent).
  std::string keyword_value(const char* keyword, const std::string& what, bool allow_missing) {
    expect_record(std::string("'") + keyword + " " + what + "'");
    const std::size_t want = 2;
    if (tokens_[0] != keyword || tokens_.size() > want || (tokens_.size() < want && !allow_missing))
      fail(std::string("'") + keyword + " " + what + "'");
    return tokens_.size() == want ? std::string(tokens_[1]) : std::string();
  }

  int count(const char* keyword) {
    const std::string v = keyword_value(keyword, "<count>", false);
    const int c = parse_int(v, std::string("a non-negative count after '") + keyword + "'");
    if (c < 0) fail(std::string("a non-negative count after '") + keyword + "'");
    return c;
  }

  double number(const char* keyword) {
    return parse_double(keyword_value(keyword, "<number>", false),
                        std::string("a finite number after '") + keyword + "'");
  }

  // Checks the current record has `n` fields described by `fields`.
  void expect_fields(std::size_t n, const std::string& fields) {
    if (tokens_.size() != n)
      fail(std::to_string(n) + " fields (" + fields + "), found " + std::to_string(tokens_.size()));
  }

  std::string_view token(std::size_t k) const { return tokens_[k]; }

  double parse_double(std::string_view token, const std::string& what) {
    // Decimal notation only: strtod would also take hexadecimal ("0x10"), "inf" and "nan".
    if (token.find_first_not_of("0123456789+-.eE") != std::string_view::npos) fail(what);
    const std::string s(token);
    char* end = nullptr;
    errno = 0;
    const double v = std::strtod(s.c_str(), &end);
    if (s.empty() || end != s.c_str() + s.size() || !std::isfinite(v)) fail(what);
    return v;
  }

  int parse_int(std::string_view token, const std::string& what) {
    const std::string s(token);
    char* end = nullptr;
    errno = 0;
    const long v = std::strtol(s.c_str(), &end, 10);
    if (s.empty() || end != s.c_str() + s.size() || errno == ERANGE ||
        v < std::numeric_limits<int>::min() || v > std::numeric_limits<int>::max())
      fail(what);
    return static_cast<int>(v);
  }

  [[noreturn]] void fail(const std::string& what) const {
    throw Error(path_ + ":" + std::to_string(line_) + ": expected " + what + ", got '" + text_ +
                "'");
  }
  [[noreturn]] void fail_eof(const std::string& what) const {
    throw Error(path_ + ":" + std::to_string(line_ + 1) + ": expected " + what +
                ", got end of file");
  }

 private:
  bool read_raw() {
    if (!std::getline(in_, text_)) return false;
    ++line_;
    if (line_ == 1) text_ = std::string(strip_utf8_bom(text_));
    require_utf8(text_, path_, static_cast<std::size_t>(line_));
    if (!text_.empty() && text_.back() == '\r') text_.pop_back();
    return true;
  }
  void split() {
    tokens_.clear();
    std::string_view rest(text_);
    while (true) {
      const std::size_t b = rest.find_first_not_of(" \t");
      if (b == std::string_view::npos) break;
      rest.remove_prefix(b);
      const std::size_t e = rest.find_first_of(" \t");
      tokens_.push_back(rest.substr(0, e));
      if (e == std::string_view::npos) break;
      rest.remove_prefix(e);
    }
  }

  std::string path_;
  std::ifstream in_;
  std::string text_;
  int line_ = 0;
  std::vector<std::string_view> tokens_;
};

}  // namespace

void write_specimen(const Specimen& spec, const std::string& path) {
  check_for_writing(spec);
  TempFile out(path);
  std::FILE* f = out.get();
  std::fprintf(f, "%s\n", kHeader);
  std::fprintf(f, "# SI units; see include/vedem/specimen/specimen_io.hpp for the layout\n");
  std::fprintf(f, "kind %s\n", spec.kind.c_str());
  std::fprintf(f, "diameter_m %.17g\n", spec.diameter_m);
  std::fprintf(f, "height_m %.17g\n", spec.height_m);
  std::fprintf(f, "phases %zu\n", spec.phase_names.size());
  for (const std::string& name : spec.phase_names) std::fprintf(f, "phase %s\n", name.c_str());
  std::fprintf(f, "particles %zu\n", spec.particles.size());
  std::fprintf(f, "# x_m y_m z_m radius_m mass_kg Ixx Iyy Izz Ixy Ixz Iyz phase\n");
  for (const Particle& p : spec.particles) {
    std::fprintf(f, "%.17g %.17g %.17g %.17g %.17g", p.x_m[0], p.x_m[1], p.x_m[2], p.radius_m,
                 p.mass_kg);
    for (double v : p.inertia_kg_m2) std::fprintf(f, " %.17g", v);
    std::fprintf(f, " %d\n", p.phase);
  }
  std::fprintf(f, "bonds %zu\n", spec.bonds.size());
  std::fprintf(f, "# i j point_x point_y point_z normal_x normal_y normal_z area_m2 length_m\n");
  for (const Bond& b : spec.bonds)
    std::fprintf(f, "%d %d %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g\n", b.i, b.j,
                 b.point_m[0], b.point_m[1], b.point_m[2], b.normal[0], b.normal[1], b.normal[2],
                 b.area_m2, b.length_m);
  std::fprintf(f, "plate_contacts %zu\n", spec.plate_contacts.size());
  std::fprintf(f, "# particle plate point_x point_y point_z area_m2 length_m\n");
  for (const PlateContact& c : spec.plate_contacts)
    std::fprintf(f, "%d %s %.17g %.17g %.17g %.17g %.17g\n", c.particle,
                 c.plate == Plate::bottom ? "bottom" : "top", c.point_m[0], c.point_m[1],
                 c.point_m[2], c.area_m2, c.length_m);
  std::fprintf(f, "end\n");
  out.commit();
}

Specimen read_specimen(const std::string& path) {
  LineReader in(path);
  in.header();
  Specimen spec;
  spec.kind = in.keyword_value("kind", "<kind>", true);
  spec.diameter_m = in.number("diameter_m");
  spec.height_m = in.number("height_m");

  const int phases = in.count("phases");
  spec.phase_names.clear();
  for (int p = 0; p < phases; ++p)
    spec.phase_names.push_back(in.keyword_value("phase", "<name>", false));

  const int n = in.count("particles");
  spec.particles.resize(n);
  const std::string particle_fields = "x_m y_m z_m radius_m mass_kg Ixx Iyy Izz Ixy Ixz Iyz phase";
  for (int k = 0; k < n; ++k) {
    in.expect_record("particle " + std::to_string(k) + " of " + std::to_string(n));
    in.expect_fields(12, particle_fields);
    Particle& p = spec.particles[k];
    double v[11];
    for (int t = 0; t < 11; ++t)
      v[t] = in.parse_double(in.token(t), "a finite number in field " + std::to_string(t + 1) +
                                              " (" + particle_fields + ")");
    p.x_m = {v[0], v[1], v[2]};
    p.radius_m = v[3];
    p.mass_kg = v[4];
    if (!(p.radius_m > 0.0))
      in.fail("a radius_m > 0 in field 4 (particle " + std::to_string(k) + ")");
    if (!(p.mass_kg > 0.0))
      in.fail("a mass_kg > 0 in field 5 (particle " + std::to_string(k) + ")");
    for (int t = 0; t < 6; ++t) p.inertia_kg_m2[t] = v[5 + t];
    p.phase = in.parse_int(in.token(11), "an integer phase in field 12");
    if (p.phase < 0 || p.phase >= phases)
      in.fail("a phase index in [0, " + std::to_string(phases) + ")");
  }

  const int m = in.count("bonds");
  spec.bonds.resize(m);
  const std::string bond_fields =
      "i j point_x point_y point_z normal_x normal_y normal_z area_m2 length_m";
  for (int k = 0; k < m; ++k) {
    in.expect_record("bond " + std::to_string(k) + " of " + std::to_string(m));
    in.expect_fields(10, bond_fields);
    Bond& b = spec.bonds[k];
    b.i = in.parse_int(in.token(0), "an integer particle index i in field 1");
    b.j = in.parse_int(in.token(1), "an integer particle index j in field 2");
    if (!(0 <= b.i && b.i < b.j && b.j < n))
      in.fail("particle indices with 0 <= i < j < " + std::to_string(n));
    double v[8];
    for (int t = 0; t < 8; ++t)
      v[t] = in.parse_double(in.token(2 + t), "a finite number in field " + std::to_string(t + 3) +
                                                  " (" + bond_fields + ")");
    b.point_m = {v[0], v[1], v[2]};
    b.normal = {v[3], v[4], v[5]};
    b.area_m2 = v[6];
    b.length_m = v[7];
  }

  const int kc = in.count("plate_contacts");
  spec.plate_contacts.resize(kc);
  const std::string contact_fields = "particle plate point_x point_y point_z area_m2 length_m";
  for (int k = 0; k < kc; ++k) {
    in.expect_record("plate contact " + std::to_string(k) + " of " + std::to_string(kc));
    in.expect_fields(7, contact_fields);
    PlateContact& c = spec.plate_contacts[k];
    c.particle = in.parse_int(in.token(0), "an integer particle index in field 1");
    if (c.particle < 0 || c.particle >= n)
      in.fail("a particle index in [0, " + std::to_string(n) + ")");
    if (in.token(1) == "bottom")
      c.plate = Plate::bottom;
    else if (in.token(1) == "top")
      c.plate = Plate::top;
    else
      in.fail("plate 'bottom' or 'top' in field 2");
    double v[5];
    for (int t = 0; t < 5; ++t)
      v[t] = in.parse_double(in.token(2 + t), "a finite number in field " + std::to_string(t + 3) +
                                                  " (" + contact_fields + ")");
    c.point_m = {v[0], v[1], v[2]};
    c.area_m2 = v[3];
    c.length_m = v[4];
  }

  in.expect_record("'end'");
  if (!(in.token(0) == "end")) in.fail("'end'");
  if (in.next()) in.fail("end of file after 'end'");
  return spec;
}

void append_vtk_points(std::string& out, const Specimen& spec, const std::string& title,
                       std::size_t extra_points, int digits) {
  out += "# vtk DataFile Version 3.0\n" + title + "\nASCII\nDATASET POLYDATA\nPOINTS " +
         std::to_string(spec.particles.size() + extra_points) + " double\n";
  for (const Particle& p : spec.particles)
    out += format_significant(p.x_m[0], digits) + ' ' + format_significant(p.x_m[1], digits) + ' ' +
           format_significant(p.x_m[2], digits) + '\n';
}

void append_vtk_vertices(std::string& out, const Specimen& spec) {
  const std::size_t n = spec.particles.size();
  if (n == 0) return;
  out += "VERTICES " + std::to_string(n) + ' ' + std::to_string(2 * n) + '\n';
  for (std::size_t k = 0; k < n; ++k) out += "1 " + std::to_string(k) + '\n';
}

namespace {

// The head line(s) of one point array of n values of `type` ("int", "double").
void append_array_head(std::string& out, const char* name, const char* type, std::size_t n,
                       VtkArrayStyle style) {
  if (style == VtkArrayStyle::field)
    out += std::string(name) + " 1 " + std::to_string(n) + ' ' + type + '\n';
  else
    out += std::string("SCALARS ") + name + ' ' + type + " 1\nLOOKUP_TABLE default\n";
}

}  // namespace

void append_vtk_phase(std::string& out, const Specimen& spec, VtkArrayStyle style) {
  append_array_head(out, "phase", "int", spec.particles.size(), style);
  for (const Particle& p : spec.particles) out += std::to_string(p.phase) + '\n';
}

void append_vtk_radius(std::string& out, const Specimen& spec, VtkArrayStyle style, int digits) {
  append_array_head(out, "radius_m", "double", spec.particles.size(), style);
  for (const Particle& p : spec.particles) out += format_significant(p.radius_m, digits) + '\n';
}

void write_specimen_vtk(const Specimen& spec, const std::string& path) {
  const std::size_t n = spec.particles.size(), m = spec.bonds.size();
  for (std::size_t k = 0; k < m; ++k)
    if (spec.bonds[k].i < 0 || spec.bonds[k].j < 0 ||
        static_cast<std::size_t>(spec.bonds[k].i) >= n ||
        static_cast<std::size_t>(spec.bonds[k].j) >= n)
      throw Error("bonds[" + std::to_string(k) + "] refers to a particle outside [0, " +
                  std::to_string(n) + ")");
  constexpr int digits = 10;
  auto num = [](double v) { return format_significant(v, digits); };
  std::string o;
  append_vtk_points(o, spec,
                    "vedem specimen " + (spec.kind.empty() ? std::string("-") : spec.kind) + ": " +
                        std::to_string(n) + " particles, " + std::to_string(m) +
                        " bonds (SI units)",
                    0, digits);
  append_vtk_vertices(o, spec);
  if (m > 0) {
    o += "LINES " + std::to_string(m) + ' ' + std::to_string(3 * m) + '\n';
    for (const Bond& b : spec.bonds)
      o += "2 " + std::to_string(b.i) + ' ' + std::to_string(b.j) + '\n';
  }
  if (n > 0) {
    // FIELD arrays rather than SCALARS: every legacy reader loads all FIELD arrays, while plain
    // vtkPolyDataReader keeps only the first SCALARS unless told otherwise.
    o += "POINT_DATA " + std::to_string(n) + "\nFIELD point_arrays 3\n";
    append_vtk_radius(o, spec, VtkArrayStyle::field, digits);
    o += "mass_kg 1 " + std::to_string(n) + " double\n";
    for (const Particle& p : spec.particles) o += num(p.mass_kg) + '\n';
    append_vtk_phase(o, spec, VtkArrayStyle::field);
    const std::string cells = std::to_string(n + m);
    o += "CELL_DATA " + cells + "\nFIELD cell_arrays 3\n";
    o += "area_m2 1 " + cells + " double\n";
    for (std::size_t k = 0; k < n; ++k) o += "0\n";
    for (const Bond& b : spec.bonds) o += num(b.area_m2) + '\n';
    o += "length_m 1 " + cells + " double\n";
    for (std::size_t k = 0; k < n; ++k) o += "0\n";
    for (const Bond& b : spec.bonds) o += num(b.length_m) + '\n';
    o += "is_bond 1 " + cells + " int\n";
    for (std::size_t k = 0; k < n; ++k) o += "0\n";
    for (std::size_t k = 0; k < m; ++k) o += "1\n";
  }
  TempFile out(path);
  std::fputs(o.c_str(), out.get());
  out.commit();
}

}  // namespace vedem
