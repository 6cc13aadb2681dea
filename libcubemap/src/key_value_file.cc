#include "cubemap/key_value_file.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "cubemap/file_format_error.h"

namespace cubemap {
namespace {

std::string trim(const std::string& s) {
  const auto begin = s.find_first_not_of(" \t\r");
  if (begin == std::string::npos) return "";
  const auto end = s.find_last_not_of(" \t\r");
  return s.substr(begin, end - begin + 1);
}

std::string unquote(const std::string& s) {
  if (s.size() >= 2 && (s.front() == '"' || s.front() == '\'') && s.back() == s.front()) {
    return s.substr(1, s.size() - 2);
  }
  return s;
}

}  // namespace

KeyValueFile KeyValueFile::read(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw FileFormatError(path, 0, "cannot open the file");
  std::stringstream buffer;
  buffer << in.rdbuf();
  return parse(buffer.str(), path);
}

KeyValueFile KeyValueFile::parse(const std::string& text, const std::string& name) {
  KeyValueFile file;
  file.name_ = name;
  std::istringstream in(text);
  std::string raw;
  int line_number = 0;
  while (std::getline(in, raw)) {
    ++line_number;
    std::string line = raw;
    if (!line.empty() && line[0] == '%') continue;  // "%YAML:1.0"
    const auto hash = line.find('#');
    if (hash != std::string::npos) line = line.substr(0, hash);
    line = trim(line);
    if (line.empty() || line == "---") continue;
    const auto colon = line.find(':');
    if (colon == std::string::npos || colon == 0) {
      throw FileFormatError(name, line_number, "expected 'key: value', got '" + line + "'");
    }
    const std::string key = trim(line.substr(0, colon));
    const std::string value = unquote(trim(line.substr(colon + 1)));
    if (file.entries_.count(key)) {
      throw FileFormatError(name, line_number,
                            "key '" + key + "' given again (first on line " +
                                std::to_string(file.entries_[key].line) + ")");
    }
    file.entries_[key] = Entry{value, line_number};
    file.order_.push_back(key);
  }
  return file;
}

int KeyValueFile::line_of(const std::string& key) const {
  const auto it = entries_.find(key);
  return it == entries_.end() ? 0 : it->second.line;
}

void KeyValueFile::fail(const std::string& key, const std::string& problem) const {
  throw FileFormatError(name_, line_of(key), "key '" + key + "': " + problem);
}

std::optional<std::string> KeyValueFile::find_string(const std::string& key) const {
  const auto it = entries_.find(key);
  if (it == entries_.end()) return std::nullopt;
  return it->second.value;
}

std::optional<double> KeyValueFile::find_double(const std::string& key) const {
  const auto text = find_string(key);
  if (!text) return std::nullopt;
  errno = 0;
  char* end = nullptr;
  const double value = std::strtod(text->c_str(), &end);
  if (text->empty() || *end != '\0' || errno == ERANGE || !std::isfinite(value)) {
    fail(key, "expected a number, got '" + *text + "'");
  }
  return value;
}

std::optional<int> KeyValueFile::find_int(const std::string& key) const {
  const auto text = find_string(key);
  if (!text) return std::nullopt;
  errno = 0;
  char* end = nullptr;
  const long value = std::strtol(text->c_str(), &end, 10);
  if (text->empty() || *end != '\0' || errno == ERANGE || value < INT32_MIN || value > INT32_MAX) {
    fail(key, "expected an integer, got '" + *text + "'");
  }
  return static_cast<int>(value);
}

std::optional<bool> KeyValueFile::find_bool(const std::string& key) const {
  const auto text = find_string(key);
  if (!text) return std::nullopt;
  if (*text == "1" || *text == "true" || *text == "True") return true;
  if (*text == "0" || *text == "false" || *text == "False") return false;
  fail(key, "expected 0/1 or true/false, got '" + *text + "'");
}

double KeyValueFile::get_double(const std::string& key) const {
  if (const auto v = find_double(key)) return *v;
  fail(key, "missing");
}

int KeyValueFile::get_int(const std::string& key) const {
  if (const auto v = find_int(key)) return *v;
  fail(key, "missing");
}

std::string KeyValueFile::get_string(const std::string& key) const {
  if (const auto v = find_string(key)) return *v;
  fail(key, "missing");
}

bool KeyValueFile::get_bool(const std::string& key) const {
  if (const auto v = find_bool(key)) return *v;
  fail(key, "missing");
}

std::vector<std::string> KeyValueFile::keys() const { return order_; }

}  // namespace cubemap
