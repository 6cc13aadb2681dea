#pragma once

#include <CLI/CLI.hpp>

namespace cubemap_cli {

/// `cubemap_slam calib convert`: one camera model fitted to another; `calib compare`: how far
/// two calibrations of one camera put its pixels apart.
void add_calib_command(CLI::App& app);

}  // namespace cubemap_cli
