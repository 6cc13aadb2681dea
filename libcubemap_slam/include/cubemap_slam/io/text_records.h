#pragma once

#include <functional>
#include <istream>
#include <sstream>
#include <string>

namespace cubemap_slam {

/// Calls `record(line_number, fields)` for every line of a text file that is neither blank nor
/// a '#' comment, `fields` reading that line. Throws cubemap::FileFormatError
/// "<path>: cannot open the <what>" when the file cannot be opened.
void for_each_record(const std::string& path, const std::string& what,
                     const std::function<void(int line, std::istringstream& fields)>& record);
/// The same over a stream already open.
void for_each_record(std::istream& in,
                     const std::function<void(int line, std::istringstream& fields)>& record);

/// A finite number; false for anything else (trailing characters included).
bool parse_number(const std::string& token, double* value);

}  // namespace cubemap_slam
