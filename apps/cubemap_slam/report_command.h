#pragma once

#include <CLI/CLI.hpp>

namespace cubemap_cli {

/// `cubemap_slam report RUN_DIR`: the run's HTML report (report_page.h).
void add_report_command(CLI::App& app);

}  // namespace cubemap_cli
