#pragma once

#include <chrono>
#include <cstddef>
#include <string>

namespace cubemap_cli {

/// Progress of a long job on standard error: a line rewritten in place on a terminal, a
/// line every 10 % otherwise.
class Progress {
 public:
  Progress(std::string what, size_t total);
  /// Reports that `done` items are finished; `detail` is shown after the counts.
  void update(size_t done, const std::string& detail = "");
  /// Ends the progress line.
  void finish();

 private:
  std::string what_;
  size_t total_;
  bool terminal_;
  size_t last_decile_ = 0;
  bool open_line_ = false;
  std::chrono::steady_clock::time_point start_;
};

}  // namespace cubemap_cli
