#pragma once

#include <CLI/CLI.hpp>

namespace cubemap_cli {

/// `cubemap_slam vocab`: trains an ORB vocabulary (hierarchical k-medians) from fisheye
/// sequences through the rig, or from ordinary photographs.
void add_vocab_command(CLI::App& app);

}  // namespace cubemap_cli
