#include "cubemap_slam/io/text_records.h"

#include <cmath>
#include <cstdlib>
#include <fstream>

#include "cubemap/file_format_error.h"

namespace cubemap_slam {

void for_each_record(const std::string& path, const std::string& what,
                     const std::function<void(int line, std::istringstream& fields)>& record) {
  std::ifstream in(path);
  if (!in) throw cubemap::FileFormatError(path, 0, "cannot open the " + what);
  for_each_record(in, record);
}

void for_each_record(std::istream& in,
                     const std::function<void(int line, std::istringstream& fields)>& record) {
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    const auto first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    std::istringstream fields(line);
    record(number, fields);
  }
}

bool parse_number(const std::string& token, double* value) {
  char* end = nullptr;
  *value = std::strtod(token.c_str(), &end);
  return !token.empty() && *end == '\0' && std::isfinite(*value);
}

}  // namespace cubemap_slam
