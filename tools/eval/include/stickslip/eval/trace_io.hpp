#pragma once
// How evaluation results are written: trace CSVs and settle times.
#include <filesystem>
#include <string>

#include "stickslip/common/json_writer.hpp"
#include "stickslip/eval/kpis.hpp"

namespace stickslip::eval {

// One row per sample: t, bit speed (true, estimated, its sd), setpoint, top-drive speed,
// surface torque, target. Written atomically.
void write_trace_csv(const std::filesystem::path& p, const Trace& tr);

// A settle time as printed in tables: "never" for a run that never settles, else seconds (%.2f).
std::string format_settle(double seconds);

// The KPI fields every run summary has, in this order: settle_s, sse_percent, ssi,
// overshoot_percent, violations (into the object js is writing).
void write_kpi_fields(JsonWriter& js, const Kpis& k);

}  // namespace stickslip::eval
