// Private: mass properties of a convex polyhedron and of its planar convex faces.
// Volume V = sum of tetrahedra (apex, face triangle); centroid c = (1/V) int x dV;
// inertia about c: I = rho (tr(S) 1 - S), S = int (x - c)(x - c)^T dV, so Ixx = rho int (y^2 + z^2)
// and the products are Ixy = -rho int x y (tensor components). Units follow the inputs (m, kg).
#pragma once

#include <array>
#include <vector>

#include "vedem/specimen/specimen.hpp"

namespace vedem::specimen_detail {

struct PolyhedronMass {
  double volume = 0.0;
  Vec3 centroid{};
  // Second moment S about the centroid: {Sxx, Syy, Szz, Sxy, Sxz, Syz} = int (x_i - c_i)(x_j - c_j)
  // dV.
  std::array<double, 6> second_moment{};
};

// Mass properties of a convex polyhedron given by its vertices and faces (each face a cyclic list
// of vertex indices, either orientation). Tetrahedra are taken from the vertex mean, which is
// strictly inside a convex polyhedron, so every tetrahedron counts with its absolute volume.
PolyhedronMass polyhedron_mass(const std::vector<Vec3>& vertices,
                               const std::vector<std::vector<int>>& faces);

// Inertia tensor {Ixx, Iyy, Izz, Ixy, Ixz, Iyz} = density * (tr(S) 1 - S) from the second moment S.
std::array<double, 6> inertia_from_second_moment(const std::array<double, 6>& s, double density);

struct PolygonArea {
  double area = 0.0;   // |sum of fan-triangle area vectors|
  Vec3 centroid{};     // area-weighted centroid of the fan triangles
  Vec3 unit_normal{};  // direction of the summed area vector (orientation of the vertex order)
};

// Area, centroid and normal of a planar convex polygon (vertices in cyclic order).
PolygonArea polygon_area(const std::vector<Vec3>& vertices, const std::vector<int>& face);

}  // namespace vedem::specimen_detail
