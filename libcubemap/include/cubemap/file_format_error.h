#pragma once

#include <stdexcept>
#include <string>

namespace cubemap {

/// A file that cannot be read or does not follow its format. what() reads
/// "<file>:<line>: <problem>" (or "<file>: <problem>" when no single line is at fault).
class FileFormatError : public std::runtime_error {
 public:
  FileFormatError(const std::string& file, int line, const std::string& problem)
      : std::runtime_error(line > 0 ? file + ":" + std::to_string(line) + ": " + problem
                                    : file + ": " + problem),
        file_(file),
        line_(line),
        problem_(problem) {}

  const std::string& file() const { return file_; }
  int line() const { return line_; }  ///< 1-based; 0 when no single line is at fault
  const std::string& problem() const { return problem_; }

 private:
  std::string file_;
  int line_;
  std::string problem_;
};

}  // namespace cubemap
