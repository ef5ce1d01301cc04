// Specimen files: a versioned plain-text format that round-trips exactly, and a VTK view.
//
// Text format, version 1 (SI units, one record per line, fields separated by spaces):
//   # vedem specimen 1                      <- first line, exactly; the version is the number
//   kind <kind>                             <- "cubic", "random", ...; may be empty
//   diameter_m <D>
//   height_m <H>
//   phases <P>                              <- then P lines: phase <name>   (no whitespace)
//   particles <N>                           <- then N lines:
//     x_m y_m z_m radius_m mass_kg Ixx Iyy Izz Ixy Ixz Iyz phase
//   bonds <M>                               <- then M lines:
//     i j point_x point_y point_z normal_x normal_y normal_z area_m2 length_m
//   plate_contacts <K>                      <- then K lines:
//     particle bottom|top point_x point_y point_z area_m2 length_m
//   end
// Other lines starting with '#' and blank lines are comments, allowed anywhere after the first
// line. Doubles are written with 17 significant digits (printf "%.17g"), which reads back to the
// same double, so write then read reproduces the specimen exactly.
//
// VTK: one legacy ASCII POLYDATA file (ParaView, VisIt). POINTS are the particle reference points;
// VERTICES hold one cell per particle and LINES one cell per bond, so cells are the N particle
// vertices followed by the M bonds. POINT_DATA (FIELD arrays): radius_m, mass_kg, phase.
// CELL_DATA (FIELD arrays): area_m2 and length_m (0 on the particle vertices) and is_bond
// (0 particle, 1 bond). Threshold is_bond >= 1 in ParaView to see the bond network alone.
// Plate contacts are not drawn.
#pragma once

#include <cstddef>
#include <string>

#include "vedem/specimen/specimen.hpp"

namespace vedem {

// Writes `spec` in the text format to `path`, through `path`.tmp renamed into place, so a failure
// never leaves a partial file at `path`. Throws vedem::Error naming the file on I/O failure, and
// naming the entry for a non-finite value, a phase name with whitespace or an unknown plate.
void write_specimen(const Specimen& spec, const std::string& path);

// Reads a text specimen. Throws vedem::Error "<path>:<line>: expected <what>, got '<text>'" for a
// malformed or truncated file, a wrong version, counts that do not match, out-of-range particle or
// phase indices, or a bond with i >= j.
Specimen read_specimen(const std::string& path);

// Writes the VTK view described above to `path` (same temporary-file rule).
void write_specimen_vtk(const Specimen& spec, const std::string& path);

// The legacy-VTK text every particle view of vedem shares: the VTK view above and `vedem
// simulate`'s particles.vtk and contacts.vtk are built from these pieces. Doubles are written with
// `digits` significant digits (format_significant: printf "%.*g"), integers as they are.
enum class VtkArrayStyle {
  field,    // "<name> 1 <n> <type>" inside a FIELD block (the view above)
  scalars,  // "SCALARS <name> <type> 1" and "LOOKUP_TABLE default"
};
// "# vtk DataFile Version 3.0", `title`, "ASCII", "DATASET POLYDATA", "POINTS <n + extra_points>
// double" and the n particle reference points x_m [m], one per line; the caller appends its
// extra_points points after them.
void append_vtk_points(std::string& out, const Specimen& spec, const std::string& title,
                       std::size_t extra_points, int digits);
// "VERTICES <n> <2n>" and one vertex cell "1 <k>" per particle (nothing without particles).
void append_vtk_vertices(std::string& out, const Specimen& spec);
// One point array: the particles' phase index ("phase", int) or radius ("radius_m" [m], double).
void append_vtk_phase(std::string& out, const Specimen& spec, VtkArrayStyle style);
void append_vtk_radius(std::string& out, const Specimen& spec, VtkArrayStyle style, int digits);

}  // namespace vedem
