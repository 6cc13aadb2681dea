#include "progress.h"

#include <unistd.h>
#include <cstdio>

namespace cubemap_cli {

Progress::Progress(std::string what, size_t total)
    : what_(std::move(what)),
      total_(total),
      terminal_(isatty(fileno(stderr)) != 0),
      start_(std::chrono::steady_clock::now()) {}

void Progress::update(size_t done, const std::string& detail) {
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const double rate = seconds > 0.0 ? done / seconds : 0.0;
  if (terminal_) {
    std::fprintf(stderr, "\r%s: %zu/%zu (%.1f/s) %s\033[K", what_.c_str(), done, total_, rate,
                 detail.c_str());
    open_line_ = true;
  } else {
    const size_t decile = total_ > 0 ? done * 10 / total_ : 10;
    if (decile > last_decile_ || done == total_) {
      last_decile_ = decile;
      std::fprintf(stderr, "%s: %zu/%zu (%.1f/s) %s\n", what_.c_str(), done, total_, rate,
                   detail.c_str());
    }
  }
  std::fflush(stderr);
}

void Progress::finish() {
  if (open_line_) std::fprintf(stderr, "\n");
  open_line_ = false;
}

}  // namespace cubemap_cli
