// Random Laguerre-Voronoi specimen (seed 002): a polydisperse sphere packing in a cylinder of
// diameter D between the plates z = 0 and z = H, bonded through its radical (Laguerre) Voronoi
// tessellation, computed with voro++.
//
// 1. Sizes. N diameters d_k are drawn uniformly in [diameter_min_m, diameter_max_m]. They are read
//    as the equivalent diameters of the Voronoi cells (cell volume ~ pi d^3 / 6): N spheres of
//    those diameters would fill the whole cylinder (for the seed 002 defaults, sum pi d^3/6
//    = 1.0048 V_cyl), so the generation spheres are scaled down by one common factor
//        s = (packing_fraction V_cyl / sum_k pi d_k^3 / 6)^(1/3),  r_k = s d_k / 2,
//    which makes their solid fraction in the cylinder exactly packing_fraction (default 0.55,
//    comfortably below random close packing, ~0.64 in bulk and lower against walls, so the
//    overlap-free state exists and the relaxation reaches it quickly). The drawn diameters set the
//    size distribution; the mean cell size follows from V_cyl / N and is reported as
//    PackingReport::cell_diameter_ratio (1 when N and the diameters agree with the cylinder).
// 2. Placement. Largest first, centres are drawn uniformly in the cylinder at the reduced radius
//    placement_radius_factor r_k (seed 002: half size), rejecting overlaps with those already
//    placed and with the walls.
// 3. Expansion and relaxation. The radii grow to r_k in expansion_stages equal steps; after each,
//    a frictionless soft-sphere relaxation removes overlaps: pair energy (1/2) delta^2 with
//    delta = r_i + r_j - |x_i - x_j| > 0, minimised by FIRE (damped dynamics, Bitzek et al. 2006)
//    with a cell list; plates and cylinder wall are hard walls (centres projected onto
//    r <= z <= H - r and sqrt(x^2 + y^2) <= D/2 - r, the outward velocity removed). The last stage
//    runs until max delta / min(r_i, r_j) < max_overlap_fraction.
// 4. Tessellation. voro++ container_poly (weights r_k: power distance |x - x_k|^2 - r_k^2), bounded
//    by the plates z = 0 and z = H, clipped laterally by the cylinder (see CylinderClip). voro++
//    runs in units of the mean cell diameter, because its tolerances are absolute (1e-11).
// 5. Bonding. Cells i < j sharing a facet of area A >= min_facet_area_fraction d_cell^2 (d_cell =
//    (6 V_cyl / (pi N))^(1/3)) are bonded: A = facet area (mean of the two cells' views), contact
//    point = facet centroid, normal = unit (x_j - x_i) of the generators, which is exactly the
//    normal of a power-diagram facet, pointing from i to j; L = |c_j - c_i| of the cell centroids.
//    Particle: reference point = cell centroid, mass = rho V_cell, inertia tensor of the polyhedral
//    cell about its centroid (tetrahedra from the vertex mean), radius_m = generation radius r_k.
//    Cells with a face on z = 0 / z = H get a PlateContact: A = that face's area, point = its
//    centroid, length = distance from the cell centroid to the plate plane.
// Progress and stop: an optional PackingMonitor is called at the start of each phase (placement,
// relaxation, tessellation, bonding) and then at most every kPackingPollEvery_s of wall time
// during it (polled per 256 placement trials, per 4096 spheres of a FIRE force evaluation, per
// cell and per facet); when it returns true the packing throws PackingStopped. The sorts of the
// drawn diameters and of the facet views are not interrupted (about 1 s per 1e7 entries), nor
// one voro++ cell.
// Measured here (Release, seed 1, all defaults): 3642 particles, 23529 bonds = 6.46 per particle
// (seed 002: 22516, 6.18), 499 / 497 cells on the bottom / top plate, cell volumes = cylinder
// volume to 1e-15, about 0.6 s. Fewer bonds come with a larger facet threshold (6.26 per particle
// at min_facet_area_fraction = 3e-3) or a denser packing (6.34 at packing_fraction = 0.60, which
// relaxes 300x slower); seed 002 does not say which rule it used.
// Units SI (m, kg, kg m^2, s). Deterministic for a given seed: std::mt19937_64 with our own
// uniform mapping, fixed iteration orders, no threads.
#pragma once

#include <functional>
#include <string>

#include "vedem/core/error.hpp"
#include "vedem/specimen/specimen.hpp"

namespace vedem {

struct RandomPackingOptions {
  double diameter_m = 8e-3;         // D
  double height_m = 2e-3;           // H (plate separation)
  int particles = 3642;             // N
  double diameter_min_m = 0.35e-3;  // equivalent cell diameters, drawn uniformly in [min, max]
  double diameter_max_m = 0.40e-3;
  unsigned seed = 1;
  double density_kg_m3 = 2000.0;
  // Relaxation stops when the largest overlap delta / min(r_i, r_j) is below this.
  double max_overlap_fraction = 0.005;
  // Solid fraction of the generation spheres in the cylinder (sets the common scale factor s).
  double packing_fraction = 0.55;
  // Radius factor at placement (seed 002: particles generated at half their size).
  double placement_radius_factor = 0.5;
  int expansion_stages = 4;                // radius steps from placement size to full size
  int max_relaxation_iterations = 200000;  // FIRE steps over all stages
  int max_placement_attempts = 1000000;    // random trials per particle before giving up
  // Facets (and plate faces) smaller than this times d_cell^2 are not bonded: they are round-off
  // slivers of near-degenerate vertices. The cell volumes are unaffected.
  double min_facet_area_fraction = 1e-6;
  // How the tessellation is clipped to the cylinder wall:
  //  polygon: each cell is cut by the planes of a regular polygon with polygon_sides sides and the
  //    same area as the circle of diameter D, so the cells tile the prism exactly and the cell
  //    volumes sum to pi D^2 H / 4 to round-off; the polygon departs from the circle by at most
  //    ~(pi/N)^2 D/2 / 3 (0.1 micrometre for D = 8 mm, 360 sides).
  //  voro_wall_cylinder: voro++'s wall_cylinder, which cuts each cell by the one plane tangent to
  //    the cylinder at the azimuth of its generator (and skips generators with x^2 + y^2 < 1e-5 in
  //    its units). The cells then poke out of the cylinder between tangent points, so their volumes
  //    exceed the cylinder's (+7.2e-4 relative for the seed 002 specimen), and the two cells of a
  //    facet near the wall clip it by different planes, so they disagree on its area (by up to 93 %
  //    measured; such bonds take the mean). Kept for comparison only.
  enum class CylinderClip { polygon, voro_wall_cylinder } clip = CylinderClip::polygon;
  int polygon_sides = 360;

  // Throws vedem::Error naming the field, its value and the rule for any invalid entry: positive
  // finite D, H, diameters and density; diameter_min_m <= diameter_max_m; particles >= 1;
  // 0 < packing_fraction <= 0.64; 0 < max_overlap_fraction < 0.5; 0 < placement_radius_factor <= 1;
  // expansion_stages >= 1; positive iteration caps; 0 <= min_facet_area_fraction < 0.01;
  // polygon_sides >= 16. The geometric feasibility (largest generation sphere fits the gap) is
  // checked by make_laguerre_packing, which knows s.
  void validate() const;
};

// What make_laguerre_packing did and measured.
struct PackingReport {
  int particles = 0;
  int bonds = 0;
  double bonds_per_particle = 0.0;   // bonds / particles (seed 002: 22516 / 3642 = 6.18)
  double sphere_porosity = 0.0;      // 1 - sum (4/3) pi r_k^3 / V_cyl of the expanded spheres
  double generation_scale = 0.0;     // s: generation diameter / drawn cell diameter
  double cell_diameter_ratio = 0.0;  // (V_cyl / sum pi d_k^3 / 6)^(1/3): realised / drawn
  int cells_on_bottom = 0, cells_on_top = 0;  // cells with a face on z = 0 / z = H (plate contacts)
  int placement_attempts = 0;                 // random trials over all particles
  double max_overlap_fraction_reached = 0.0;  // max delta / min(r_i, r_j) after the relaxation
  int relaxation_iterations = 0;              // FIRE steps over all stages
  double total_cell_volume_m3 = 0.0;          // sum of the cell volumes
  double cylinder_volume_m3 = 0.0;            // pi D^2 H / 4
  double mean_faces_per_cell = 0.0;           // all faces, walls and plates included
  int facets_dropped = 0;                     // particle facets below the area threshold
  int one_sided_facets = 0;                   // facets above the threshold seen by one cell only
  double max_facet_area_mismatch = 0.0;       // max |A_ij - A_ji| / max(A_ij, A_ji) over bonds
  double packing_s = 0.0, tessellation_s = 0.0, wall_s = 0.0;  // wall-clock times

  // Multi-line human-readable account of the figures above.
  std::string full_report() const;
};

// Where a packing is, for a progress line: `done` of `total` (particles placed, FIRE steps of the
// max_relaxation_iterations budget, cells tessellated, facet views bonded).
struct PackingProgress {
  std::string phase;  // "placement" | "relaxation" | "tessellation" | "bonding"
  long long done = 0, total = 0;
  double wall_s = 0.0;  // since the packing started
};

// Called during a packing (see above); returns true to stop it.
using PackingMonitor = std::function<bool(const PackingProgress&)>;

// Wall seconds between two calls of the monitor within a phase (at most).
inline constexpr double kPackingPollEvery_s = 0.2;

// Thrown when the monitor asked the packing to stop.
class PackingStopped : public Error {
 public:
  using Error::Error;
};

// Generates the specimen described above (kind = "random", one phase "mastic"). Particles are in
// placement order (largest generation sphere first); bonds sorted by (i, j); plate contacts by
// particle, bottom before top. Throws vedem::Error on invalid options, when a sphere cannot be
// placed within max_placement_attempts, when the relaxation does not reach max_overlap_fraction
// within max_relaxation_iterations, or when voro++ loses a cell.
Specimen make_laguerre_packing(const RandomPackingOptions& options, PackingReport* report = nullptr,
                               const PackingMonitor& monitor = PackingMonitor());

}  // namespace vedem
