// The DEM system size guard (system/system_size.hpp): the estimate made before assembly matches
// the assembled layout, and a system that would not fit in memory is refused naming the estimate.
#include <catch2/catch.hpp>

#include "small_specimen.hpp"
#include "vedem/core/error.hpp"
#include "vedem/system/dem_system.hpp"
#include "vedem/system/system_size.hpp"

using namespace vedem;
using namespace vedem::testing;
using Catch::Matchers::Contains;

TEST_CASE("system size estimate: states exactly, Jacobian nonzeros bounded, for every plate option",
          "[system][size]") {
  const Specimen s = small_specimen(3, 3, 4, true);
  const auto mats = two_phase_materials();
  for (const SystemOptions& o : all_plate_options()) {
    const SystemSizeEstimate e = estimate_system_size(s, mats, o);
    const DemSystem sys(s, mats, o);
    CHECK(e.states == static_cast<double>(sys.layout().state));
    // The estimate is the bound the assembly reserves; the assembled pattern is within it and
    // not far below it (each contact's blocks are dense).
    const double nnz = static_cast<double>(sys.jacobian().nnz());
    CHECK(e.jacobian_nonzeros >= nnz);
    CHECK(e.jacobian_nonzeros <= 2.0 * nnz);
    CHECK(e.bytes == 128.0 * e.states + 32.0 * e.jacobian_nonzeros);
  }
}

TEST_CASE("system size guard: a system larger than the memory is refused with the estimate",
          "[system][size]") {
  const Specimen s = small_specimen(3, 3, 4, true);
  const SystemSizeEstimate e = estimate_system_size(s, two_phase_materials(), SystemOptions{});
  REQUIRE(e.bytes > 1000.0);
  // memory_bytes = 1000: an impossible case for any system.
  CHECK_THROWS_WITH(require_system_fits(e, 1000, s),
                    Contains(std::to_string(s.particles.size()) + " particles") &&
                        Contains("bytes") && Contains("states") && Contains("Jacobian nonzeros") &&
                        Contains("more than the 1000 bytes of physical memory"));
  CHECK_NOTHROW(require_system_fits(e, static_cast<std::uint64_t>(e.bytes) + 1, s));
  CHECK_NOTHROW(require_system_fits(e, 0, s));  // unknown memory: no check
}

TEST_CASE("system size guard, part by part: the model alone, then what each solver allocates",
          "[system][size]") {
  const Specimen s = small_specimen(3, 3, 4, true);
  const SystemSizeEstimate e = estimate_system_size(s, two_phase_materials(), SystemOptions{});
  // The parts: the whole is the state vectors and the Jacobian; the model's own records are a
  // fraction of them (a contact record against its chains' states and Jacobian blocks).
  CHECK(e.bytes == e.state_bytes + e.jacobian_bytes);
  CHECK(e.state_bytes == 128.0 * e.states);
  CHECK(e.model_bytes > 0.0);
  CHECK(e.model_bytes < e.bytes);
  CHECK_THROWS_WITH(require_part_fits(2e9, 1000, "the assembled Jacobian", 36, 120),
                    Contains("36 particles and 120 contacts") &&
                        Contains("for the assembled Jacobian") &&
                        Contains("more than the 1000 bytes of physical memory"));
  CHECK_NOTHROW(require_part_fits(999.0, 1000, "x", 1, 1));
  CHECK_NOTHROW(require_part_fits(2e9, 0, "x", 1, 1));  // unknown memory: no check
}
