// vedem::calibrate MSCR data: measured multiple stress creep and recovery results (AASHTO T 350
// summary values, one row per replicate) and their replicate statistics.
// File columns (header names; extra columns are ignored): material, rep, T_C,
//   R_0.1kPa_fraction, R_3.2kPa_fraction   recovery at 0.1 and 3.2 kPa [fraction, 0..1]
//   Jnr_0.1kPa_1_kPa, Jnr_3.2kPa_1_kPa     non-recoverable creep compliance [1/kPa]
// (data/tfhrc_ptf_mscr_lanes1-5.csv). Jnr stays in 1/kPa here, the unit of the file and of T 350.
#pragma once

#include <string>
#include <vector>

namespace vedem::calibrate {

struct MscrMeasurement {
  std::string material;
  int rep = 1;
  double T_C = 0.0;
  double R_01 = 0.0, R_32 = 0.0;      // fraction
  double Jnr_01 = 0.0, Jnr_32 = 0.0;  // 1/kPa
  std::size_t line = 0;
};

// Mean and sample standard deviation over the replicates of one material.
struct MscrSummary {
  std::string material;
  double T_C = 0.0;
  int replicates = 0;
  double R_01 = 0.0, R_32 = 0.0, Jnr_01 = 0.0, Jnr_32 = 0.0;  // means
  double sd_R_01 = 0.0, sd_R_32 = 0.0, sd_Jnr_01 = 0.0, sd_Jnr_32 = 0.0;
};

// Throws vedem::Error naming the file, line and column for a missing column, a non-numeric
// field, R outside [0, 1), Jnr <= 0, or a material whose replicates differ in temperature.
std::vector<MscrMeasurement> read_mscr_file(const std::string& path);
std::vector<MscrMeasurement> parse_mscr_text(const std::string& text, const std::string& source);
// The summary of `material`; throws naming the file's materials when it is absent.
MscrSummary summarise_mscr(const std::vector<MscrMeasurement>& rows, const std::string& material);
// The materials in file order.
std::vector<std::string> mscr_materials(const std::vector<MscrMeasurement>& rows);

}  // namespace vedem::calibrate
