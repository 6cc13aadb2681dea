#include "memory_usage.h"

#include <fstream>
#include <sstream>
#include <string>

namespace cubemap_cli {
namespace {

double status_field_mb(const std::string& field) {
  std::ifstream status("/proc/self/status");
  for (std::string line; std::getline(status, line);) {
    if (line.compare(0, field.size(), field) != 0 || line.size() <= field.size() ||
        line[field.size()] != ':')
      continue;
    std::istringstream value(line.substr(field.size() + 1));
    double kb = 0.0;
    value >> kb;  // "VmRSS:   123456 kB"
    return kb / 1024.0;
  }
  return 0.0;
}

}  // namespace

double resident_mb() { return status_field_mb("VmRSS"); }
double peak_resident_mb() { return status_field_mb("VmHWM"); }

}  // namespace cubemap_cli
