#pragma once

#include <CLI/CLI.hpp>

namespace cubemap_cli {

/// `cubemap_slam eval`: ATE / RPE of a trajectory against ground truth.
void add_eval_command(CLI::App& app);

}  // namespace cubemap_cli
