#include "specimen/polyhedron.hpp"

#include <cmath>

#include "specimen/vec3_ops.hpp"

namespace vedem::specimen_detail {

PolyhedronMass polyhedron_mass(const std::vector<Vec3>& vertices,
                               const std::vector<std::vector<int>>& faces) {
  PolyhedronMass out;
  if (vertices.empty()) return out;
  Vec3 apex{0.0, 0.0, 0.0};
  for (const Vec3& v : vertices) apex = add(apex, v);
  apex = scale(apex, 1.0 / static_cast<double>(vertices.size()));

  // Moments about the apex: V, first moment m1 = int r dV, second moment s = int r r^T dV.
  double volume = 0.0;
  Vec3 m1{0.0, 0.0, 0.0};
  std::array<double, 6> s{};
  for (const std::vector<int>& face : faces) {
    if (face.size() < 3) continue;
    const Vec3 a = sub(vertices[face[0]], apex);
    for (std::size_t t = 1; t + 1 < face.size(); ++t) {
      const Vec3 b = sub(vertices[face[t]], apex);
      const Vec3 c = sub(vertices[face[t + 1]], apex);
      const double v = std::abs(dot(a, cross(b, c))) / 6.0;
      const Vec3 sum = add(add(a, b), c);
      volume += v;
      m1 = add(m1, scale(sum, v / 4.0));
      // int_tet r_i r_j dV = V/20 (sum_k p_k,i p_k,j + sum_i sum_j) for a tetrahedron (0, a, b, c).
      const double f = v / 20.0;
      s[0] += f * (a[0] * a[0] + b[0] * b[0] + c[0] * c[0] + sum[0] * sum[0]);
      s[1] += f * (a[1] * a[1] + b[1] * b[1] + c[1] * c[1] + sum[1] * sum[1]);
      s[2] += f * (a[2] * a[2] + b[2] * b[2] + c[2] * c[2] + sum[2] * sum[2]);
      s[3] += f * (a[0] * a[1] + b[0] * b[1] + c[0] * c[1] + sum[0] * sum[1]);
      s[4] += f * (a[0] * a[2] + b[0] * b[2] + c[0] * c[2] + sum[0] * sum[2]);
      s[5] += f * (a[1] * a[2] + b[1] * b[2] + c[1] * c[2] + sum[1] * sum[2]);
    }
  }
  out.volume = volume;
  if (!(volume > 0.0)) return out;
  const Vec3 d = scale(m1, 1.0 / volume);  // centroid relative to the apex
  out.centroid = add(apex, d);
  // Parallel-axis shift to the centroid: S_c = S_apex - V d d^T.
  out.second_moment = {s[0] - volume * d[0] * d[0], s[1] - volume * d[1] * d[1],
                       s[2] - volume * d[2] * d[2], s[3] - volume * d[0] * d[1],
                       s[4] - volume * d[0] * d[2], s[5] - volume * d[1] * d[2]};
  return out;
}

std::array<double, 6> inertia_from_second_moment(const std::array<double, 6>& s, double density) {
  return {density * (s[1] + s[2]), density * (s[0] + s[2]), density * (s[0] + s[1]),
          -density * s[3],         -density * s[4],         -density * s[5]};
}

PolygonArea polygon_area(const std::vector<Vec3>& vertices, const std::vector<int>& face) {
  PolygonArea out;
  if (face.size() < 3) return out;
  const Vec3& p0 = vertices[face[0]];
  Vec3 area_vector{0.0, 0.0, 0.0};
  std::vector<Vec3> tri_vectors;
  std::vector<Vec3> tri_centroids;
  for (std::size_t t = 1; t + 1 < face.size(); ++t) {
    const Vec3& p1 = vertices[face[t]];
    const Vec3& p2 = vertices[face[t + 1]];
    const Vec3 av = scale(cross(sub(p1, p0), sub(p2, p0)), 0.5);
    area_vector = add(area_vector, av);
    tri_vectors.push_back(av);
    tri_centroids.push_back(scale(add(add(p0, p1), p2), 1.0 / 3.0));
  }
  out.area = norm(area_vector);
  if (!(out.area > 0.0)) {
    out.centroid = p0;
    return out;
  }
  out.unit_normal = scale(area_vector, 1.0 / out.area);
  Vec3 weighted{0.0, 0.0, 0.0};
  double weight = 0.0;
  for (std::size_t t = 0; t < tri_vectors.size(); ++t) {
    const double w = dot(tri_vectors[t], out.unit_normal);
    weighted = add(weighted, scale(tri_centroids[t], w));
    weight += w;
  }
  out.centroid = weight > 0.0 ? scale(weighted, 1.0 / weight) : p0;
  return out;
}

}  // namespace vedem::specimen_detail
