#pragma once

#include <string>

namespace cubemap_cli {

/// The HTML report of a run folder: one self-contained page (Chart.js and three.js inlined,
/// the run's numbers embedded) that opens offline. It reads stats.json, trajectory.txt,
/// keyframes.txt, map.ply and, when there is one, the ground truth (`groundtruth`, or the
/// folder's groundtruth.txt): the estimate, keyframes and map are drawn in the ground truth's
/// frame (Sim(3) alignment), else in the map's own.
///
/// The page has fixed panels, `report_panel_layout()` says where (for tests that look at a
/// screenshot); once everything is drawn it sets `data-status="drawn"` on <body>, or
/// `data-status="error: ..."` when a script failed.
std::string run_report_html(const std::string& run_folder, const std::string& groundtruth = "");

/// Writes the report atomically to `out` (default: RUN_FOLDER/report.html).
void write_run_report(const std::string& run_folder, const std::string& out,
                      const std::string& groundtruth = "");

/// The panels' boxes on the page (CSS pixels, page at 1360 px wide): one line per panel,
/// "id x y width height", the chart area inside the panel's title.
std::string report_panel_layout();

}  // namespace cubemap_cli
