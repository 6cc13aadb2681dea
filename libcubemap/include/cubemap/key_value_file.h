#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

namespace cubemap {

/// A flat "key: value" file as OpenCV's FileStorage YAML configurations of ORB-SLAM and its
/// derivatives use them ("%YAML:1.0" header, '#' comments, one scalar per line). Each value
/// remembers its line so that errors name it. Nested maps and sequences are not supported.
class KeyValueFile {
 public:
  /// Reads and parses `path`. Throws FileFormatError for an unreadable file, a line without
  /// a key, or a key given twice.
  static KeyValueFile read(const std::string& path);
  /// Parses text that came from `name` (used in error messages).
  static KeyValueFile parse(const std::string& text, const std::string& name);

  const std::string& name() const { return name_; }
  bool has(const std::string& key) const { return entries_.count(key) > 0; }
  /// Line of a key, 0 when absent.
  int line_of(const std::string& key) const;

  /// Typed access; throws FileFormatError naming the key (and its line) when the key is
  /// missing or its value does not parse.
  double get_double(const std::string& key) const;
  int get_int(const std::string& key) const;
  std::string get_string(const std::string& key) const;
  bool get_bool(const std::string& key) const;  ///< 0/1, true/false
  std::optional<double> find_double(const std::string& key) const;
  std::optional<int> find_int(const std::string& key) const;
  std::optional<std::string> find_string(const std::string& key) const;
  std::optional<bool> find_bool(const std::string& key) const;

  /// Keys in file order.
  std::vector<std::string> keys() const;

 private:
  struct Entry {
    std::string value;
    int line = 0;
  };
  [[noreturn]] void fail(const std::string& key, const std::string& problem) const;

  std::string name_;
  std::map<std::string, Entry> entries_;
  std::vector<std::string> order_;
};

}  // namespace cubemap
