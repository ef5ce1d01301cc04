// vedem::Specimen: a bonded particle assembly between two plates, as built by the generators in
// cubic_array.hpp and laguerre_packing.hpp and read by the assembled system.
// Geometry is SI (m, kg, kg m^2). The plates are the planes z = 0 (bottom, fixed) and
// z = height_m (top, driven); the specimen axis is the z axis through x = y = 0.
#pragma once

#include <array>
#include <string>
#include <vector>

namespace vedem {

using Vec3 = std::array<double, 3>;

enum class Plate : int { none = -1, bottom = 0, top = 1 };

struct Particle {
  Vec3 x_m{};             // reference point: the mass centre
  double radius_m = 0.0;  // sphere radius (cubic) or generating radius (Laguerre)
  double mass_kg = 0.0;
  // Inertia tensor about the mass centre, kg m^2: {Ixx, Iyy, Izz, Ixy, Ixz, Iyz}.
  std::array<double, 6> inertia_kg_m2{};
  int phase = 0;  // index into Specimen::phase_names
};

// A bond between particles i < j. The normal points from i towards j.
struct Bond {
  int i = 0, j = 0;
  Vec3 point_m{};         // contact point (facet centroid, or midpoint for the cubic array)
  Vec3 normal{};          // unit normal
  double area_m2 = 0.0;   // contact area A
  double length_m = 0.0;  // centre distance L = |x_j - x_i|
};

// A particle touching a plate. The normal points from the particle into the plate (-z bottom, +z
// top).
struct PlateContact {
  int particle = 0;
  Plate plate = Plate::bottom;
  Vec3 point_m{};         // contact point on the plate plane
  double area_m2 = 0.0;   // contact area (the cell face on the plate, or the bond area)
  double length_m = 0.0;  // distance from the particle reference point to the plate plane
};

struct Specimen {
  std::string kind;  // "cubic" or "random" (Laguerre)
  double diameter_m = 0.0;
  double height_m = 0.0;  // plate separation
  std::vector<std::string> phase_names{"mastic"};
  std::vector<Particle> particles;
  std::vector<Bond> bonds;
  std::vector<PlateContact> plate_contacts;
};

}  // namespace vedem
