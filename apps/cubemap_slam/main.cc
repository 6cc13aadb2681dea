// cubemap_slam: one executable, one subcommand per job.
#include <glog/logging.h>
#include <CLI/CLI.hpp>
#include <csignal>
#include <exception>
#include <iostream>

#include "calib_command.h"
#include "cubemap/version.h"
#include "eval_command.h"
#include "remap_command.h"
#include "report_command.h"
#include "run_command.h"
#include "synth_command.h"
#include "vocab_command.h"

int main(int argc, char** argv) {
  // Ceres reports rejected Levenberg-Marquardt steps as glog warnings: routine in bundle
  // adjustment (a step that puts a point behind its face), noise on a terminal.
  FLAGS_minloglevel = google::GLOG_ERROR;
  // Under a file-size limit (ulimit -f) a write past it then fails with EFBIG and is
  // reported like a full disk, instead of the signal killing the process.
  std::signal(SIGXFSZ, SIG_IGN);
  CLI::App app{"cubemap_slam: monocular SLAM for fisheye cameras through a cubemap"};
  app.set_version_flag("--version", std::string("cubemap_slam ") + cubemap::version());
  app.require_subcommand(1);
  cubemap_cli::add_remap_command(app);
  cubemap_cli::add_run_command(app);
  cubemap_cli::add_synth_command(app);
  cubemap_cli::add_eval_command(app);
  cubemap_cli::add_vocab_command(app);
  cubemap_cli::add_calib_command(app);
  cubemap_cli::add_report_command(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    // One line, like every other error; usage problems exit with 2.
    std::cerr << "cubemap_slam: error: " << e.what() << " (see --help)" << std::endl;
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "cubemap_slam: error: " << e.what() << std::endl;
    return 1;
  }
  return 0;
}
