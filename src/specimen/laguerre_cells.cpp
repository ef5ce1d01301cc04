#include "specimen/laguerre_cells.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <voro++.hh>

#include "specimen/polyhedron.hpp"
#include "vedem/core/constants.hpp"
#include "vedem/core/error.hpp"

namespace vedem::specimen_detail {

namespace {

// Cuts cell c (generator at g, scaled units) by the polygon's side planes until every vertex lies
// inside the polygon. The side k has outward normal at angle (k + 1/2) 2 pi / N and apothem a; the
// side a point is furthest outside of is the one whose angular sector holds the point.
void clip_to_polygon(voro::voronoicell_neighbor& c, const Vec3& g, int sides, double apothem,
                     std::vector<double>& vertices, int cell_id) {
  const double sector = 2.0 * kPi / sides;
  const double inner2 = apothem * apothem;
  for (int iteration = 0; iteration <= sides + 8; ++iteration) {
    c.vertices(g[0], g[1], g[2], vertices);
    double worst = 0.0;
    int worst_side = -1;
    for (std::size_t v = 0; v + 2 < vertices.size(); v += 3) {
      const double px = vertices[v], py = vertices[v + 1];
      if (px * px + py * py <= inner2) continue;
      double theta = std::atan2(py, px);
      if (theta < 0.0) theta += 2.0 * kPi;
      int k = static_cast<int>(std::floor(theta / sector));
      k = ((k % sides) + sides) % sides;
      const double phi = (k + 0.5) * sector;
      const double excess = px * std::cos(phi) + py * std::sin(phi) - apothem;
      if (excess > worst) {
        worst = excess;
        worst_side = k;
      }
    }
    // voro++ decides vertex sides with an absolute tolerance of 1e-11; 1e-10 is beyond it.
    if (worst <= 1e-10) return;
    const double phi = (worst_side + 0.5) * sector;
    const double nx = std::cos(phi), ny = std::sin(phi);
    // Plane n . (g + r) = a  <=>  n . r = rsq / 2 with rsq = 2 (a - n . g).
    if (!c.nplane(nx, ny, 0.0, 2.0 * (apothem - nx * g[0] - ny * g[1]), kFaceSide))
      throw Error("voro++ deleted the cell of particle " + std::to_string(cell_id) +
                  " at the cylinder clip (its generator lies outside the cylinder)");
  }
  throw Error("cylinder clip of cell " + std::to_string(cell_id) + " did not converge within " +
              std::to_string(sides + 8) + " cuts");
}

}  // namespace

double equal_area_polygon_circumradius(double radius, int sides) {
  return radius * std::sqrt(2.0 * kPi / (sides * std::sin(2.0 * kPi / sides)));
}

std::vector<LaguerreCell> laguerre_cells(const TessellationInput& input, PackingPoll& poll) {
  const std::size_t n = input.generators.size();
  const double u = input.length_unit;
  const double inv = 1.0 / u;
  const double radius = input.cylinder_radius * inv, height = input.height * inv;
  const double circumradius = equal_area_polygon_circumradius(radius, input.polygon_sides);
  const double apothem = circumradius * std::cos(kPi / input.polygon_sides);
  // The box must hold the clipped cells: polygon or tangent-plane wedges stay within 1.2 R.
  const double half = 1.2 * std::max(radius, circumradius);

  // About 5 particles per computational block, voro++'s recommended occupancy.
  const double box_volume = 4.0 * half * half * height;
  const double edge = std::cbrt(box_volume * 5.0 / std::max<std::size_t>(n, 1));
  const int nxy = std::max(1, static_cast<int>(std::lround(2.0 * half / edge)));
  const int nz = std::max(1, static_cast<int>(std::lround(height / edge)));
  voro::container_poly con(-half, half, -half, half, 0.0, height, nxy, nxy, nz, false, false, false,
                           8);
  voro::wall_cylinder wall(0.0, 0.0, 0.0, 0.0, 0.0, 1.0, radius, kFaceSide);
  if (input.clip == ClipKind::voro_wall_cylinder) con.add_wall(wall);
  const long long total = static_cast<long long>(n);
  for (std::size_t k = 0; k < n; ++k) {
    poll("tessellation", 0, total);
    const Vec3& g = input.generators[k];
    con.put(static_cast<int>(k), g[0] * inv, g[1] * inv, g[2] * inv, input.radii[k] * inv);
  }

  std::vector<LaguerreCell> cells(n);
  std::vector<char> seen(n, 0);
  voro::voronoicell_neighbor c;
  voro::c_loop_all loop(con);
  std::vector<double> vertex_coords;
  std::vector<int> face_vertices, neighbors;
  std::vector<Vec3> vertices;
  std::vector<std::vector<int>> faces;
  const double u2 = u * u, u3 = u2 * u, u5 = u3 * u2;
  long long computed = 0;
  if (loop.start()) do {
      poll("tessellation", computed++, total);
      const int id = loop.pid();
      if (id < 0 || static_cast<std::size_t>(id) >= n || seen[id])
        throw Error("voro++ returned an unexpected particle id " + std::to_string(id));
      seen[id] = 1;
      if (!con.compute_cell(c, loop))
        throw Error("voro++ could not compute the cell of particle " + std::to_string(id));
      Vec3 g;
      loop.pos(g[0], g[1], g[2]);
      if (input.clip == ClipKind::polygon)
        clip_to_polygon(c, g, input.polygon_sides, apothem, vertex_coords, id);

      c.vertices(g[0], g[1], g[2], vertex_coords);
      c.face_vertices(face_vertices);
      c.neighbors(neighbors);
      vertices.resize(vertex_coords.size() / 3);
      for (std::size_t v = 0; v < vertices.size(); ++v)
        vertices[v] = {vertex_coords[3 * v], vertex_coords[3 * v + 1], vertex_coords[3 * v + 2]};
      faces.clear();
      for (std::size_t p = 0; p < face_vertices.size();) {
        const int m = face_vertices[p];
        faces.emplace_back(face_vertices.begin() + p + 1, face_vertices.begin() + p + 1 + m);
        p += static_cast<std::size_t>(m) + 1;
      }
      if (faces.size() != neighbors.size())
        throw Error("voro++ gave " + std::to_string(faces.size()) + " faces but " +
                    std::to_string(neighbors.size()) + " neighbours for cell " +
                    std::to_string(id));

      const PolyhedronMass mass = polyhedron_mass(vertices, faces);
      const double voro_volume = c.volume();
      if (!(std::abs(mass.volume - voro_volume) <= 1e-9 * voro_volume))
        throw Error("cell " + std::to_string(id) + ": face-based volume " +
                    format_value(mass.volume) + " disagrees with voro++'s " +
                    format_value(voro_volume) + " (units of length_unit^3)");
      LaguerreCell& cell = cells[id];
      cell.volume = mass.volume * u3;
      cell.centroid = {mass.centroid[0] * u, mass.centroid[1] * u, mass.centroid[2] * u};
      for (int k = 0; k < 6; ++k) cell.second_moment[k] = mass.second_moment[k] * u5;
      cell.faces.reserve(faces.size());
      for (std::size_t f = 0; f < faces.size(); ++f) {
        const int nb = neighbors[f];
        if (nb < 0 && nb != kFaceBottom && nb != kFaceTop && nb != kFaceSide)
          throw Error("cell " + std::to_string(id) + " reaches the container box side " +
                      std::to_string(nb) + "; the cylinder clip failed");
        const PolygonArea pa = polygon_area(vertices, faces[f]);
        CellFace face;
        face.neighbor = nb;
        face.area = pa.area * u2;
        face.centroid = {pa.centroid[0] * u, pa.centroid[1] * u, pa.centroid[2] * u};
        cell.faces.push_back(face);
      }
    } while (loop.inc());
  for (std::size_t k = 0; k < n; ++k)
    if (!seen[k])
      throw Error("voro++ did not return particle " + std::to_string(k) +
                  " (its generator lies outside the container)");
  return cells;
}

}  // namespace vedem::specimen_detail
