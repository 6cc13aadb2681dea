#pragma once

#include <CLI/CLI.hpp>

namespace cubemap_cli {

/// `cubemap_slam run`: monocular SLAM on a dataset folder or a video file.
void add_run_command(CLI::App& app);

}  // namespace cubemap_cli
