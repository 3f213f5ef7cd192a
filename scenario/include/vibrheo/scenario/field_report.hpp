#pragma once
/// \file field_report.hpp
/// The main job's outputs for a field scenario (docs/scenarios.md "Outputs"): summary.json, the data behind
/// the plots (column.csv, fem.csv, newmark.csv for a slope, motion.csv), and report.md, each written
/// atomically. The PNGs are drawn from these files by scripts/plot_scenario.py.

#include <string>
#include <vector>

#include "vibrheo/scenario/field_scenario.hpp"

namespace vibrheo::scenario {

/// Depth intervals in words: "0.001 - 50 m, 60 m" (a one-point interval as one depth), `none` when empty.
using rheology::depth_intervals_text;

/// The weakened depth range under the law's uncertainty, in words, for the report and the command's summary:
/// "weakens (95 %) from a top between .. and .. m to a bottom between .. and .. m" when at least 97.5 % of the
/// draws weaken, "does not weaken (95 %): ..." when at most 2.5 % do, otherwise the fraction that weakens with
/// the range of those; "" without draws.
std::string weakened_range_text(const DepthUncertainty& u);

/// Writes summary.json and the CSV files into `dir` (created if needed); returns their paths.
std::vector<std::string> write_field_data(const FieldResult& result, const std::string& dir);

/// The summary as JSON text (what summary.json holds).
std::string field_summary_json(const FieldResult& result);

/// The report (Markdown): inputs, groups, verdicts, what was active and why, the law and its envelope, the
/// uncertainty, the FEM response (and Newmark/Jibson for a slope), the figures in `figures` (file names
/// relative to the report) and `plot_note` (why figures are missing, when they are).
std::string field_report_markdown(const FieldResult& result, const std::vector<std::string>& figures,
                                  const std::string& plot_note = "");

/// Writes DIR/report.md; returns its path.
std::string write_field_report(const FieldResult& result, const std::string& dir, const std::vector<std::string>& figures,
                               const std::string& plot_note = "");

}  // namespace vibrheo::scenario
