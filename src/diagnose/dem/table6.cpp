#include "vedem/diagnose/dem/table6.hpp"

namespace vedem::diagnose::dem {

Table6 table6(const DemLawRun& baseline, const DemLawRun& extended, const DemLawRun* aggregate) {
  Table6 t;
  for (std::size_t i = 0;
       i < baseline.per_temperature.size() && i < extended.per_temperature.size() &&
       (!aggregate || i < aggregate->per_temperature.size());
       ++i) {
    const auto& b = baseline.per_temperature[i];
    const auto& e = extended.per_temperature[i];
    Table6Row r{b.T_C, b.law_vs_data, b.dem_vs_data, e.law_vs_data, e.dem_vs_data, std::nullopt};
    if (aggregate) r.dem_aggregate = aggregate->per_temperature[i].dem_vs_data;
    t.rows.push_back(r);
  }
  t.all = Table6Row{0.0,
                    baseline.model_form,
                    baseline.dem_vs_data,
                    extended.model_form,
                    extended.dem_vs_data,
                    std::nullopt};
  if (aggregate) t.all.dem_aggregate = aggregate->dem_vs_data;
  return t;
}

}  // namespace vedem::diagnose::dem
