// Tests of the private polyhedron and tessellation helpers against closed forms: a box and a
// tetrahedron, and the Laguerre cells of a cubic lattice of equal spheres (cubes of side a).
#include <catch2/catch.hpp>
#include <cmath>

#include "../../src/specimen/laguerre_cells.hpp"
#include "../../src/specimen/polyhedron.hpp"

using namespace vedem;
using namespace vedem::specimen_detail;

TEST_CASE("polyhedron mass properties of a box and a tetrahedron", "[geometry]") {
  // Box [0, a] x [0, b] x [0, c], shifted: S_xx = V a^2 / 12.
  const double a = 2, b = 3, c = 5;
  const Vec3 o{1, -2, 0.5};
  std::vector<Vec3> v;
  for (int i = 0; i < 8; ++i)
    v.push_back({o[0] + a * (i & 1), o[1] + b * ((i >> 1) & 1), o[2] + c * ((i >> 2) & 1)});
  const std::vector<std::vector<int>> faces = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                                               {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  const PolyhedronMass m = polyhedron_mass(v, faces);
  const double vol = a * b * c;
  CHECK(m.volume == Approx(vol).epsilon(1e-14));
  CHECK(m.centroid[0] == Approx(o[0] + a / 2).epsilon(1e-14));
  CHECK(m.centroid[1] == Approx(o[1] + b / 2).epsilon(1e-14));
  CHECK(m.centroid[2] == Approx(o[2] + c / 2).epsilon(1e-14));
  CHECK(m.second_moment[0] == Approx(vol * a * a / 12).epsilon(1e-13));
  CHECK(m.second_moment[1] == Approx(vol * b * b / 12).epsilon(1e-13));
  CHECK(m.second_moment[2] == Approx(vol * c * c / 12).epsilon(1e-13));
  CHECK(std::abs(m.second_moment[3]) < 1e-12);
  const auto inertia = inertia_from_second_moment(m.second_moment, 2.0);
  CHECK(inertia[0] == Approx(2.0 * vol * (b * b + c * c) / 12).epsilon(1e-13));

  // Tetrahedron (0, e1, e2, e3): V = 1/6, centroid 1/4, S about the origin: V/20 (diag 2, off 1).
  const std::vector<Vec3> t = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  const PolyhedronMass mt = polyhedron_mass(t, {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}});
  CHECK(mt.volume == Approx(1.0 / 6).epsilon(1e-14));
  CHECK(mt.centroid[2] == Approx(0.25).epsilon(1e-14));
  const double v6 = 1.0 / 6;
  CHECK(mt.second_moment[0] == Approx(v6 / 20 * 2 - v6 / 16).epsilon(1e-13));
  CHECK(mt.second_moment[3] == Approx(v6 / 20 * 1 - v6 / 16).epsilon(1e-13));

  const PolygonArea pa = polygon_area(v, faces[0]);
  CHECK(pa.area == Approx(a * b).epsilon(1e-14));
  CHECK(pa.centroid[0] == Approx(o[0] + a / 2).epsilon(1e-14));
  CHECK(std::abs(pa.unit_normal[2]) == Approx(1.0));
}

TEST_CASE("Laguerre cells of a cubic lattice are cubes", "[geometry]") {
  // Equal spheres at (i + 1/2) a on a lattice; interior cells are cubes of side a.
  const double a = 1e-4, radius = 6.05 * a, height = 4 * a;
  TessellationInput in;
  in.cylinder_radius = radius;
  in.height = height;
  in.length_unit = a;
  for (int i = -6; i < 6; ++i)
    for (int j = -6; j < 6; ++j)
      for (int k = 0; k < 4; ++k) {
        const Vec3 g{(i + 0.5) * a, (j + 0.5) * a, (k + 0.5) * a};
        if (std::hypot(g[0], g[1]) < radius - a) {
          in.generators.push_back(g);
          in.radii.push_back(0.4 * a);
        }
      }
  PackingPoll poll;
  const std::vector<LaguerreCell> cells = laguerre_cells(in, poll);
  REQUIRE(cells.size() == in.generators.size());
  double total = 0;
  int cubes = 0;
  for (std::size_t k = 0; k < cells.size(); ++k) {
    total += cells[k].volume;
    const Vec3& g = in.generators[k];
    // Cells whose cube lies well inside the cylinder are not touched by the wall.
    if (std::hypot(std::abs(g[0]) + a / 2, std::abs(g[1]) + a / 2) < radius - 1.5 * a) {
      ++cubes;
      CHECK(cells[k].volume == Approx(a * a * a).epsilon(1e-10));
      CHECK(cells[k].centroid[0] == Approx(g[0]).margin(1e-15));
      CHECK(cells[k].centroid[2] == Approx(g[2]).margin(1e-15));
      CHECK(cells[k].second_moment[0] == Approx(a * a * a * a * a / 12).epsilon(1e-9));
      CHECK(std::abs(cells[k].second_moment[4]) < 1e-12 * a * a * a * a * a);
      CHECK(cells[k].faces.size() == 6);
      for (const CellFace& f : cells[k].faces) CHECK(f.area == Approx(a * a).epsilon(1e-10));
    }
  }
  CHECK(cubes > 20);
  CHECK(total == Approx(3.14159265358979323846 * radius * radius * height).epsilon(1e-12));
}
