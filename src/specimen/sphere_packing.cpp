#include "specimen/sphere_packing.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <string>

#include "specimen/random_uniform.hpp"
#include "vedem/core/error.hpp"

namespace vedem::specimen_detail {

namespace {

// Uniform cell list over the box [-R, R]^2 x [0, H]; every cell edge is >= the largest contact
// distance, so a sphere's partners lie in its own and the 26 surrounding cells.
class CellGrid {
 public:
  CellGrid(double radius, double height, double min_edge) : radius_(radius) {
    n_[0] = n_[1] = std::max(1, static_cast<int>(std::floor(2.0 * radius / min_edge)));
    n_[2] = std::max(1, static_cast<int>(std::floor(height / min_edge)));
    inv_edge_[0] = inv_edge_[1] = n_[0] / (2.0 * radius);
    inv_edge_[2] = n_[2] / height;
    head_.assign(static_cast<std::size_t>(n_[0]) * n_[1] * n_[2], -1);
  }
  int cell_coordinate(int axis, double x) const {
    const double shifted = axis < 2 ? x + radius_ : x;
    const int c = static_cast<int>(std::floor(shifted * inv_edge_[axis]));
    return std::min(std::max(c, 0), n_[axis] - 1);
  }
  int cell_of(const Vec3& x) const {
    return (cell_coordinate(0, x[0]) * n_[1] + cell_coordinate(1, x[1])) * n_[2] +
           cell_coordinate(2, x[2]);
  }
  void clear(std::size_t particles) {
    std::fill(head_.begin(), head_.end(), -1);
    next_.assign(particles, -1);
  }
  void insert(int particle, const Vec3& x) {
    const int c = cell_of(x);
    next_[particle] = head_[c];
    head_[c] = particle;
  }
  // Calls f(j) for every particle j in the 27 cells around x.
  template <class F>
  void for_each_near(const Vec3& x, F&& f) const {
    const int cx = cell_coordinate(0, x[0]), cy = cell_coordinate(1, x[1]),
              cz = cell_coordinate(2, x[2]);
    for (int ix = std::max(cx - 1, 0); ix <= std::min(cx + 1, n_[0] - 1); ++ix)
      for (int iy = std::max(cy - 1, 0); iy <= std::min(cy + 1, n_[1] - 1); ++iy)
        for (int iz = std::max(cz - 1, 0); iz <= std::min(cz + 1, n_[2] - 1); ++iz)
          for (int j = head_[(ix * n_[1] + iy) * n_[2] + iz]; j >= 0; j = next_[j]) f(j);
  }

 private:
  double radius_;
  int n_[3];
  double inv_edge_[3];
  std::vector<int> head_;
  std::vector<int> next_;
};

// Projects a centre onto the admissible region of a sphere of radius r and removes the outward
// velocity component at an active wall.
void project_inside(Vec3& x, Vec3& v, double r, double radius, double height) {
  if (x[2] < r) {
    x[2] = r;
    v[2] = std::max(v[2], 0.0);
  } else if (x[2] > height - r) {
    x[2] = height - r;
    v[2] = std::min(v[2], 0.0);
  }
  const double rho_max = radius - r;
  const double rho2 = x[0] * x[0] + x[1] * x[1];
  if (rho2 > rho_max * rho_max) {
    const double rho = std::sqrt(rho2);
    const double ex = x[0] / rho, ey = x[1] / rho;
    x[0] = ex * rho_max;
    x[1] = ey * rho_max;
    const double vr = v[0] * ex + v[1] * ey;
    if (vr > 0.0) {
      v[0] -= vr * ex;
      v[1] -= vr * ey;
    }
  }
}

struct ForceResult {
  double max_overlap_fraction = 0.0;
};

// Pair forces f = delta n for overlapping pairs (energy (1/2) delta^2), unit stiffness.
// `poll` runs every 4096 spheres: one evaluation of 1e6 spheres in random memory order takes
// seconds (cache misses), longer than a stop may wait.
ForceResult compute_forces(const std::vector<Vec3>& x, const std::vector<double>& r, CellGrid& grid,
                           std::vector<Vec3>& force, const std::function<void()>& poll) {
  const std::size_t n = x.size();
  grid.clear(n);
  for (std::size_t i = 0; i < n; ++i) grid.insert(static_cast<int>(i), x[i]);
  for (Vec3& f : force) f = {0.0, 0.0, 0.0};
  ForceResult out;
  for (std::size_t i = 0; i < n; ++i) {
    if ((i & 4095) == 0) poll();
    const Vec3& xi = x[i];
    const double ri = r[i];
    grid.for_each_near(xi, [&](int j) {
      if (j <= static_cast<int>(i)) return;
      const double dx = x[j][0] - xi[0], dy = x[j][1] - xi[1], dz = x[j][2] - xi[2];
      const double contact = ri + r[j];
      const double d2 = dx * dx + dy * dy + dz * dz;
      if (d2 >= contact * contact) return;
      const double d = std::sqrt(d2);
      const double delta = contact - d;
      out.max_overlap_fraction = std::max(out.max_overlap_fraction, delta / std::min(ri, r[j]));
      if (d <= 0.0) return;  // coincident centres: no direction; neighbours will separate them
      const double s = delta / d;
      force[i][0] -= s * dx;
      force[i][1] -= s * dy;
      force[i][2] -= s * dz;
      force[j][0] += s * dx;
      force[j][1] += s * dy;
      force[j][2] += s * dz;
    });
  }
  return out;
}

// FIRE minimisation of the overlap energy at fixed radii until the largest overlap fraction is
// below tolerance or the iteration budget is spent. Returns the last measured overlap fraction.
double relax(std::vector<Vec3>& x, const std::vector<double>& r, double radius, double height,
             CellGrid& grid, double tolerance, int max_iterations, int& iterations,
             PackingPoll& poll) {
  // FIRE parameters (Bitzek et al. 2006) in units of the mean radius, unit mass and stiffness.
  const double dt_max = 0.2, f_inc = 1.1, f_dec = 0.5, alpha0 = 0.1, f_alpha = 0.99;
  const int n_min = 5;
  double dt = 0.05, alpha = alpha0;
  int n_positive = 0;
  const std::size_t n = x.size();
  std::vector<Vec3> v(n, Vec3{0.0, 0.0, 0.0}), f(n);
  // The radii may just have grown: bring every sphere inside the walls first.
  for (std::size_t i = 0; i < n; ++i) project_inside(x[i], v[i], r[i], radius, height);
  const std::function<void()> step_poll = [&] { poll("relaxation", iterations, max_iterations); };
  double overlap = compute_forces(x, r, grid, f, step_poll).max_overlap_fraction;
  while (overlap >= tolerance && iterations < max_iterations) {
    step_poll();
    double power = 0.0, f2 = 0.0, v2 = 0.0;
    for (std::size_t i = 0; i < n; ++i)
      for (int d = 0; d < 3; ++d) power += f[i][d] * v[i][d];
    if (power > 0.0) {
      if (++n_positive > n_min) {
        dt = std::min(dt * f_inc, dt_max);
        alpha *= f_alpha;
      }
    } else {
      n_positive = 0;
      dt *= f_dec;
      alpha = alpha0;
      for (Vec3& vi : v) vi = {0.0, 0.0, 0.0};
    }
    for (std::size_t i = 0; i < n; ++i)
      for (int d = 0; d < 3; ++d) v[i][d] += dt * f[i][d];
    for (std::size_t i = 0; i < n; ++i)
      for (int d = 0; d < 3; ++d) {
        f2 += f[i][d] * f[i][d];
        v2 += v[i][d] * v[i][d];
      }
    const double mix = f2 > 0.0 ? alpha * std::sqrt(v2 / f2) : 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      for (int d = 0; d < 3; ++d) {
        v[i][d] = (1.0 - alpha) * v[i][d] + mix * f[i][d];
        x[i][d] += dt * v[i][d];
      }
      project_inside(x[i], v[i], r[i], radius, height);
    }
    ++iterations;
    overlap = compute_forces(x, r, grid, f, step_poll).max_overlap_fraction;
  }
  return overlap;
}

}  // namespace

SpherePackingResult pack_spheres_in_cylinder(const SpherePackingInput& input,
                                             std::mt19937_64& engine, PackingPoll& poll) {
  const std::size_t n = input.radii.size();
  SpherePackingResult out;
  if (n == 0) return out;
  double mean_r = 0.0, max_r = 0.0;
  for (double r : input.radii) {
    mean_r += r;
    max_r = std::max(max_r, r);
  }
  mean_r /= static_cast<double>(n);
  // Work in units of the mean radius (the FIRE step sizes assume it).
  const double unit = mean_r;
  const double radius = input.cylinder_radius / unit, height = input.height / unit;
  std::vector<double> r(n);
  for (std::size_t i = 0; i < n; ++i) r[i] = input.radii[i] / unit;
  const double r_max = max_r / unit;
  CellGrid grid(radius, height, 2.0 * r_max);

  // Placement at reduced radius, largest first, rejecting overlaps with walls and placed spheres.
  const double f0 = input.placement_radius_factor;
  std::vector<Vec3> x(n);
  grid.clear(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double ri = f0 * r[i];
    const double rho_max = radius - ri;
    bool placed = false;
    for (int attempt = 0; attempt < input.max_placement_attempts && !placed; ++attempt) {
      if ((attempt & 255) == 0)
        poll("placement", static_cast<long long>(i), static_cast<long long>(n));
      ++out.placement_attempts;
      const Vec3 c{rho_max * (2.0 * uniform01(engine) - 1.0),
                   rho_max * (2.0 * uniform01(engine) - 1.0),
                   ri + (height - 2.0 * ri) * uniform01(engine)};
      if (c[0] * c[0] + c[1] * c[1] > rho_max * rho_max) continue;
      bool free = true;
      grid.for_each_near(c, [&](int j) {
        if (!free) return;
        const double dx = x[j][0] - c[0], dy = x[j][1] - c[1], dz = x[j][2] - c[2];
        const double contact = ri + f0 * r[j];
        if (dx * dx + dy * dy + dz * dz < contact * contact) free = false;
      });
      if (free) {
        x[i] = c;
        grid.insert(static_cast<int>(i), c);
        placed = true;
      }
    }
    if (!placed)
      throw Error("max_placement_attempts = " + std::to_string(input.max_placement_attempts) +
                  " reached placing sphere " + std::to_string(i) + " of " + std::to_string(n) +
                  " at reduced radius; lower placement_radius_factor or packing_fraction");
  }

  // Staged radius expansion, each stage relaxed; the last to the requested tolerance.
  std::vector<double> rs(n);
  const int stages = input.expansion_stages;
  double overlap = 0.0;
  for (int s = 1; s <= stages; ++s) {
    const double factor = f0 + (1.0 - f0) * static_cast<double>(s) / stages;
    for (std::size_t i = 0; i < n; ++i) rs[i] = factor * r[i];
    const bool last = s == stages;
    const double tolerance =
        last ? input.max_overlap_fraction : std::max(input.max_overlap_fraction, 0.05);
    overlap = relax(x, rs, radius, height, grid, tolerance, input.max_relaxation_iterations,
                    out.relaxation_iterations, poll);
  }
  out.max_overlap_fraction = overlap;
  if (!(overlap < input.max_overlap_fraction))
    throw Error("max_relaxation_iterations = " + std::to_string(input.max_relaxation_iterations) +
                " reached with largest overlap fraction " + format_value(overlap) +
                ", must be < max_overlap_fraction = " + format_value(input.max_overlap_fraction) +
                "; lower packing_fraction or raise max_relaxation_iterations");
  out.centres.resize(n);
  for (std::size_t i = 0; i < n; ++i)
    out.centres[i] = {x[i][0] * unit, x[i][1] * unit, x[i][2] * unit};
  return out;
}

}  // namespace vedem::specimen_detail
