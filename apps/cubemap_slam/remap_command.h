#pragma once

#include <CLI/CLI.hpp>

namespace cubemap_cli {

/// `cubemap_slam remap`: fisheye images to cube faces or the unfolded cross.
void add_remap_command(CLI::App& app);

}  // namespace cubemap_cli
