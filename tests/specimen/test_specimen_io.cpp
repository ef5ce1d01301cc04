// Tests of the specimen text format (exact round trip, located errors) and the VTK writer.
#include <catch2/catch.hpp>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "vedem/core/error.hpp"
#include "vedem/specimen/cubic_array.hpp"
#include "vedem/specimen/laguerre_packing.hpp"
#include "vedem/specimen/phases.hpp"
#include "vedem/specimen/specimen_io.hpp"

using namespace vedem;
namespace fs = std::filesystem;

namespace {

std::string temp_path(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / "vedem_test_specimen";
  fs::create_directories(dir);
  return (dir / name).string();
}

std::vector<std::string> read_lines(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

void write_lines(const std::string& path, const std::vector<std::string>& lines) {
  std::ofstream out(path);
  for (const std::string& l : lines) out << l << '\n';
}

void require_identical(const Specimen& a, const Specimen& b) {
  REQUIRE(a.kind == b.kind);
  REQUIRE(a.diameter_m == b.diameter_m);
  REQUIRE(a.height_m == b.height_m);
  REQUIRE(a.phase_names == b.phase_names);
  REQUIRE(a.particles.size() == b.particles.size());
  REQUIRE(a.bonds.size() == b.bonds.size());
  REQUIRE(a.plate_contacts.size() == b.plate_contacts.size());
  for (std::size_t k = 0; k < a.particles.size(); ++k) {
    const Particle &p = a.particles[k], &q = b.particles[k];
    REQUIRE(p.x_m == q.x_m);
    REQUIRE(p.radius_m == q.radius_m);
    REQUIRE(p.mass_kg == q.mass_kg);
    REQUIRE(p.inertia_kg_m2 == q.inertia_kg_m2);
    REQUIRE(p.phase == q.phase);
  }
  for (std::size_t k = 0; k < a.bonds.size(); ++k) {
    const Bond &x = a.bonds[k], &y = b.bonds[k];
    REQUIRE(x.i == y.i);
    REQUIRE(x.j == y.j);
    REQUIRE(x.point_m == y.point_m);
    REQUIRE(x.normal == y.normal);
    REQUIRE(x.area_m2 == y.area_m2);
    REQUIRE(x.length_m == y.length_m);
  }
  for (std::size_t k = 0; k < a.plate_contacts.size(); ++k) {
    const PlateContact &x = a.plate_contacts[k], &y = b.plate_contacts[k];
    REQUIRE(x.particle == y.particle);
    REQUIRE(x.plate == y.plate);
    REQUIRE(x.point_m == y.point_m);
    REQUIRE(x.area_m2 == y.area_m2);
    REQUIRE(x.length_m == y.length_m);
  }
}

// The line number (1-based) of the first line starting with `prefix`.
int line_of(const std::vector<std::string>& lines, const std::string& prefix) {
  for (std::size_t k = 0; k < lines.size(); ++k)
    if (lines[k].rfind(prefix, 0) == 0) return static_cast<int>(k) + 1;
  return -1;
}

}  // namespace

TEST_CASE("specimen text round trip is exact", "[io]") {
  RandomPackingOptions o;
  o.diameter_m = 2.65e-3;
  o.height_m = 1.5e-3;
  o.particles = 300;
  Specimen s = make_laguerre_packing(o);
  assign_phases_random(s, {"mastic", "aggregate"}, {0.7, 0.3}, 5);
  const std::string path = temp_path("roundtrip_random.txt");
  write_specimen(s, path);
  CHECK_FALSE(fs::exists(path + ".tmp"));
  const std::vector<std::string> lines = read_lines(path);
  REQUIRE(lines.at(0) == "# vedem specimen 1");
  require_identical(s, read_specimen(path));

  // A second write of what was read is byte-identical.
  const std::string path2 = temp_path("roundtrip_random2.txt");
  write_specimen(read_specimen(path), path2);
  CHECK(read_lines(path2) == lines);

  Specimen c = make_cubic_array(CubicArrayOptions{});
  c.kind = "";  // an empty kind survives too
  const std::string pc = temp_path("roundtrip_cubic.txt");
  write_specimen(c, pc);
  require_identical(c, read_specimen(pc));

  Specimen empty;
  const std::string pe = temp_path("roundtrip_empty.txt");
  write_specimen(empty, pe);
  require_identical(empty, read_specimen(pe));
}

TEST_CASE("corrupted specimen files give errors naming file and line", "[io]") {
  Specimen s = make_cubic_array(CubicArrayOptions{});
  const std::string good = temp_path("good.txt");
  write_specimen(s, good);
  const std::vector<std::string> lines = read_lines(good);
  const std::string bad = temp_path("bad.txt");

  // A number replaced by text in the fifth particle line.
  {
    std::vector<std::string> l = lines;
    const int first = line_of(l, "particles ") + 2;  // after the column comment
    const int target = first + 4;
    std::string& t = l[target - 1];
    t = "abc" + t.substr(t.find(' '));
    write_lines(bad, l);
    CHECK_THROWS_WITH(read_specimen(bad),
                      Catch::StartsWith(bad + ":" + std::to_string(target) +
                                        ": expected a finite number in field 1"));
  }
  // A negative radius, a zero mass and a hexadecimal number in particle lines: each refused.
  {
    const int first = line_of(lines, "particles ") + 2;
    const auto field_replaced = [&](int line, int field, const std::string& value) {
      std::vector<std::string> l = lines;
      std::istringstream in(l[line - 1]);
      std::vector<std::string> f;
      for (std::string w; in >> w;) f.push_back(w);
      f[field - 1] = value;
      std::string joined;
      for (const auto& w : f) joined += (joined.empty() ? "" : " ") + w;
      l[line - 1] = joined;
      write_lines(bad, l);
    };
    field_replaced(first + 2, 4, "-1e-4");
    CHECK_THROWS_WITH(read_specimen(bad),
                      Catch::StartsWith(bad + ":" + std::to_string(first + 2) +
                                        ": expected a radius_m > 0 in field 4"));
    field_replaced(first, 5, "0");
    CHECK_THROWS_WITH(read_specimen(bad), Catch::StartsWith(bad + ":" + std::to_string(first) +
                                                            ": expected a mass_kg > 0 in field 5"));
    field_replaced(first + 1, 1, "0x10");
    CHECK_THROWS_WITH(read_specimen(bad),
                      Catch::StartsWith(bad + ":" + std::to_string(first + 1) +
                                        ": expected a finite number in field 1"));
  }
  // A byte-order mark is read over; a Latin-1 byte is refused at its line.
  {
    std::vector<std::string> l = lines;
    l[0] = "\xEF\xBB\xBF" + l[0];
    write_lines(bad, l);
    CHECK(read_specimen(bad).particles.size() == s.particles.size());
    l = lines;
    l[2] += " # caf\xE9";
    write_lines(bad, l);
    CHECK_THROWS_WITH(read_specimen(bad), Catch::Contains(bad + ":3:") && Catch::Contains("0xE9"));
  }
  // A bond with i >= j.
  {
    std::vector<std::string> l = lines;
    const int target = line_of(l, "bonds ") + 2;
    l[target - 1] =
        "5 5" + l[target - 1].substr(l[target - 1].find(' ', l[target - 1].find(' ') + 1));
    write_lines(bad, l);
    CHECK_THROWS_WITH(read_specimen(bad),
                      Catch::StartsWith(bad + ":" + std::to_string(target) +
                                        ": expected particle indices with 0 <= i < j <"));
  }
  // A missing field in a plate contact.
  {
    std::vector<std::string> l = lines;
    const int target = line_of(l, "plate_contacts ") + 2;
    l[target - 1] = l[target - 1].substr(0, l[target - 1].rfind(' '));
    write_lines(bad, l);
    CHECK_THROWS_WITH(read_specimen(bad), Catch::StartsWith(bad + ":" + std::to_string(target) +
                                                            ": expected 7 fields"));
  }
  // Truncated file.
  {
    std::vector<std::string> l(lines.begin(), lines.begin() + 20);
    write_lines(bad, l);
    CHECK_THROWS_WITH(read_specimen(bad), Catch::StartsWith(bad + ":21: expected particle") &&
                                              Catch::EndsWith("got end of file"));
  }
  // Wrong version and wrong header.
  {
    std::vector<std::string> l = lines;
    l[0] = "# vedem specimen 2";
    write_lines(bad, l);
    CHECK_THROWS_WITH(read_specimen(bad), Catch::StartsWith(bad + ":1: expected version 1"));
    l[0] = "hello";
    write_lines(bad, l);
    CHECK_THROWS_WITH(read_specimen(bad), Catch::StartsWith(bad + ":1: expected the header"));
  }
  // Count larger than the records that follow.
  {
    std::vector<std::string> l = lines;
    const int target = line_of(l, "particles ");
    l[target - 1] = "particles " + std::to_string(s.particles.size() + 1);
    write_lines(bad, l);
    CHECK_THROWS_WITH(read_specimen(bad), Catch::Contains("expected 12 fields") ||
                                              Catch::Contains("expected particle"));
  }
  // Trailing garbage after end.
  {
    std::vector<std::string> l = lines;
    l.push_back("surprise");
    write_lines(bad, l);
    CHECK_THROWS_WITH(read_specimen(bad), Catch::StartsWith(bad + ":" + std::to_string(l.size()) +
                                                            ": expected end of file after 'end'"));
  }
  CHECK_THROWS_WITH(read_specimen(temp_path("does_not_exist.txt")),
                    Catch::StartsWith("cannot open"));
}

TEST_CASE("a failed write leaves no file behind", "[io]") {
  Specimen s = make_cubic_array(CubicArrayOptions{});
  const std::string path = temp_path("no_such_dir/specimen.txt");
  CHECK_THROWS_AS(write_specimen(s, path), vedem::Error);
  CHECK_FALSE(fs::exists(path));
  s.particles[3].mass_kg = std::nan("");
  const std::string p2 = temp_path("nan.txt");
  fs::remove(p2);
  CHECK_THROWS_WITH(write_specimen(s, p2), "particles[3].mass_kg = nan must be finite");
  CHECK_FALSE(fs::exists(p2));
  CHECK_FALSE(fs::exists(p2 + ".tmp"));
}

TEST_CASE("VTK polydata of particles and bonds", "[io]") {
  Specimen s = make_cubic_array(CubicArrayOptions{});
  const std::string path = temp_path("specimen.vtk");
  write_specimen_vtk(s, path);
  const std::vector<std::string> l = read_lines(path);
  const std::size_t n = s.particles.size(), m = s.bonds.size();
  REQUIRE(l.at(0) == "# vtk DataFile Version 3.0");
  CHECK(l.at(2) == "ASCII");
  CHECK(l.at(3) == "DATASET POLYDATA");
  CHECK(l.at(4) == "POINTS " + std::to_string(n) + " double");
  CHECK(line_of(l, "VERTICES " + std::to_string(n) + " " + std::to_string(2 * n)) > 0);
  CHECK(line_of(l, "LINES " + std::to_string(m) + " " + std::to_string(3 * m)) > 0);
  CHECK(line_of(l, "POINT_DATA " + std::to_string(n)) > 0);
  CHECK(line_of(l, "CELL_DATA " + std::to_string(n + m)) > 0);
  for (const char* name : {"radius_m", "mass_kg", "phase"})
    CHECK(line_of(l, std::string(name) + " 1 " + std::to_string(n) + " ") > 0);
  for (const char* name : {"area_m2", "length_m", "is_bond"})
    CHECK(line_of(l, std::string(name) + " 1 " + std::to_string(n + m) + " ") > 0);
  // Lines: header 5, n points, 1 + n vertices, 1 + m lines, 2 + 3 (1 + n) point data,
  // 2 + 3 (1 + n + m) cell data.
  CHECK(l.size() == 5 + n + (1 + n) + (1 + m) + 2 + 3 * (1 + n) + 2 + 3 * (1 + n + m));
}
