#pragma once

#include <CLI/CLI.hpp>

namespace cubemap_cli {

/// `cubemap_slam synth`: renders a synthetic fisheye sequence with ground truth.
void add_synth_command(CLI::App& app);

}  // namespace cubemap_cli
