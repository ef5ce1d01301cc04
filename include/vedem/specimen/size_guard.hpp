// vedem specimen size guard: the number of particles a specimen's options ask for, estimated from
// the options alone, and the rule that refuses a specimen before anything is allocated when the
// count overflows the particle index or the specimen would not fit in this machine's memory.
//   cubic array:  N ~ nz * pi (rl + 1/2)^2, nz = floor(H / 2r), rl = (D/2 - r) / 2r (an upper
//                 bound on the lattice sites of a layer with i^2 + j^2 <= rl^2);
//   random:       N as given.
// Memory of the specimen itself: N (sizeof(Particle) + 4 sizeof(Bond)) bytes (bonds counted once:
// 3 per particle in a cubic array, 3.2-3.3 in a random packing; the rest covers plate contacts).
// The DEM system assembled on it needs far more.
#pragma once

#include <cstdint>
#include <string>

#include "vedem/specimen/cubic_array.hpp"

namespace vedem {

// Particles a cubic array of these options holds (an upper bound, in double: no overflow).
double estimated_cubic_particles(const CubicArrayOptions& options);

// Bytes the specimen of n particles takes (particles, bonds and plate contacts).
double estimated_specimen_bytes(double particles);

// Throws vedem::Error when `particles` (an estimate) exceeds `max_particles` or its specimen would
// need more than the physical memory: "<what>: <estimate> particles (<bytes> GB) ... ". `what`
// names the keys and values that gave the estimate, e.g. "diameter_m = 2, radius_m = 1e-07".
void require_specimen_fits(double particles, double max_particles, const std::string& what);

// Physical memory of this machine in bytes (sysconf), or 0 when unknown.
std::uint64_t physical_memory_bytes();

}  // namespace vedem
