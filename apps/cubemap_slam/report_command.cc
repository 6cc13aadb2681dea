#include "report_command.h"

#include <iostream>
#include <memory>

#include "report_page.h"

namespace cubemap_cli {
namespace {

struct ReportOptions {
  std::string folder, out, groundtruth;
  bool layout = false;
};

}  // namespace

void add_report_command(CLI::App& app) {
  auto o = std::make_shared<ReportOptions>();
  CLI::App* cmd = app.add_subcommand(
      "report",
      "One self-contained HTML page of a run folder: summary, trajectory over the "
      "ground truth, error, points and time per frame, mapping, the map in 3D");
  cmd->add_option("RUN_DIR", o->folder, "A folder `run` wrote")->required();
  cmd->add_option("--out", o->out, "The page (default: RUN_DIR/report.html)");
  cmd->add_option("--gt", o->groundtruth,
                  "Ground truth (TUM), if the run folder has no groundtruth.txt");
  cmd->add_flag("--layout", o->layout,
                "Print where each panel's chart is on the page (id x y width height, CSS px)");
  cmd->callback([o]() {
    write_run_report(o->folder, o->out, o->groundtruth);
    std::cout << "report: wrote " << (o->out.empty() ? o->folder + "/report.html" : o->out)
              << std::endl;
    if (o->layout) std::cout << report_panel_layout();
  });
}

}  // namespace cubemap_cli
