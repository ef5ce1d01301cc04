// Private: the radical (Laguerre) Voronoi cells of weighted generators in a cylinder between two
// plates, computed with voro++ and reduced to what the bonding needs (cell mass properties and,
// per face, the neighbour, area and centroid). Inputs and outputs in SI (m); voro++ itself runs in
// units of length_unit because its tolerances are absolute.
#pragma once

#include <array>
#include <vector>

#include "packing_poll.hpp"  // (relative: the tests include this header by path)
#include "vedem/specimen/specimen.hpp"

namespace vedem::specimen_detail {

// Face neighbour codes besides particle indices >= 0 (voro++ numbers the container walls -1..-6).
constexpr int kFaceBottom = -5;  // z = 0
constexpr int kFaceTop = -6;     // z = H
constexpr int kFaceSide = -7;    // the cylinder clip

struct CellFace {
  int neighbor = 0;
  double area = 0.0;  // m^2
  Vec3 centroid{};    // m
};

struct LaguerreCell {
  double volume = 0.0;                    // m^3
  Vec3 centroid{};                        // m
  std::array<double, 6> second_moment{};  // int (x - c)_i (x - c)_j dV, m^5 (see polyhedron.hpp)
  std::vector<CellFace> faces;
};

enum class ClipKind { polygon, voro_wall_cylinder };

struct TessellationInput {
  double cylinder_radius = 0.0;  // m
  double height = 0.0;           // m
  std::vector<Vec3> generators;  // m, strictly inside the cylinder and between the plates
  std::vector<double> radii;     // m, the power-diagram weights
  double length_unit = 1.0;      // m, voro++ works in multiples of this
  ClipKind clip = ClipKind::polygon;
  int polygon_sides = 360;
};

// One cell per generator, in generator order. Throws vedem::Error if voro++ deletes a cell or
// the face geometry disagrees with voro++'s own volume (internal consistency check).
// `poll` (may be default: no monitor) is called per generator put and per cell computed.
std::vector<LaguerreCell> laguerre_cells(const TessellationInput& input, PackingPoll& poll);

// Circumradius of the regular polygon with `sides` sides whose area equals pi radius^2.
double equal_area_polygon_circumradius(double radius, int sides);

}  // namespace vedem::specimen_detail
