#include "test_support/oracle.h"

#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace cubemap_test {

Oracle read_oracle(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open");
  Oracle oracle;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    if (line[0] == '#') {
      const auto pos = line.find("m_row=");
      if (pos != std::string::npos) {
        std::sscanf(line.c_str() + pos, "m_row=%lf m_col=%lf", &oracle.example_row,
                    &oracle.example_col);
      }
      continue;
    }
    if (line.rfind("kind,", 0) == 0) continue;
    std::stringstream fields(line);
    std::string cell;
    std::vector<std::string> cells;
    while (std::getline(fields, cell, ',')) cells.push_back(cell);
    if (cells.size() != 8) throw std::runtime_error(path + ": bad row '" + line + "'");
    OracleRow row;
    row.kind = cells[0];
    row.row = std::stod(cells[1]);
    row.col = std::stod(cells[2]);
    row.ray = Eigen::Vector3d(std::stod(cells[3]), std::stod(cells[4]), std::stod(cells[5]));
    row.row_back = std::stod(cells[6]);
    row.col_back = std::stod(cells[7]);
    oracle.rows.push_back(row);
  }
  return oracle;
}

}  // namespace cubemap_test
