#pragma once

#include <CLI/CLI.hpp>

namespace cubemap_cli {

/// `cubemap_slam calib convert`: one camera model fitted to another.
void add_calib_command(CLI::App& app);

}  // namespace cubemap_cli
