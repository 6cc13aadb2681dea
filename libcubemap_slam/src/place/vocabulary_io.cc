#include "cubemap_slam/place/vocabulary_io.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>

#include "cubemap/file_format_error.h"
#include "cubemap_slam/io/atomic_file.h"
#include "cubemap_slam/io/binary_io.h"

namespace cubemap_slam {
namespace {

constexpr char kMagic[8] = {'C', 'M', 'V', 'O', 'C', 'A', 'B', '\0'};
constexpr uint32_t kVersion = 1;
constexpr size_t kHeaderBytes = 8 + 4 * 4;
constexpr size_t kRecordBytes = 4 + 1 + 32 + 8;
constexpr size_t kMaxNodes = 100'000'000;

template <typename T>
void put(std::string& out, const T& value) {
  out.append(reinterpret_cast<const char*>(&value), sizeof(T));
}

template <typename T>
T get(const std::string& in, size_t offset) {
  T value;
  std::memcpy(&value, in.data() + offset, sizeof(T));
  return value;
}

[[noreturn]] void fail_at(const std::string& name, size_t offset, const std::string& problem) {
  throw cubemap::FileFormatError(name, 0, "at byte " + std::to_string(offset) + ": " + problem);
}

Vocabulary parse_binary(const std::string& bytes, const std::string& name) {
  if (bytes.size() < kHeaderBytes + 8)
    fail_at(name, bytes.size(), "truncated: shorter than the header");
  const uint32_t version = get<uint32_t>(bytes, 8);
  if (version != kVersion)
    fail_at(name, 8, "version " + std::to_string(version) + " is not supported (1 is)");
  const uint32_t k = get<uint32_t>(bytes, 12);
  const uint32_t levels = get<uint32_t>(bytes, 16);
  const uint32_t count = get<uint32_t>(bytes, 20);
  if (count < 2 || count > kMaxNodes)
    fail_at(name, 20, "node count " + std::to_string(count) + " is out of range");
  const size_t expected = kHeaderBytes + (count - 1) * kRecordBytes + 8;
  if (bytes.size() < expected) {
    fail_at(name, bytes.size(),
            "truncated: " + std::to_string(count) + " nodes need " + std::to_string(expected) +
                " bytes");
  }
  if (bytes.size() > expected) fail_at(name, expected, "unexpected bytes after the checksum");
  const uint64_t stored = get<uint64_t>(bytes, expected - 8);
  if (stored != fnv1a(bytes.data(), expected - 8))
    fail_at(name, expected - 8, "checksum mismatch: the file is damaged");
  std::vector<VocabularyNode> nodes(count);
  for (uint32_t id = 1; id < count; ++id) {
    const size_t at = kHeaderBytes + (id - 1) * kRecordBytes;
    VocabularyNode& n = nodes[id];
    n.parent = get<uint32_t>(bytes, at);
    const uint8_t leaf = get<uint8_t>(bytes, at + 4);
    if (leaf > 1) fail_at(name, at + 4, "leaf flag must be 0 or 1");
    n.word = leaf ? 0 : kNoWord;
    std::memcpy(n.descriptor.data(), bytes.data() + at + 5, 32);
    n.weight = get<double>(bytes, at + 37);
    if (n.parent >= id) fail_at(name, at, "node " + std::to_string(id) + ": parent after it");
    if (nodes[n.parent].word != kNoWord)
      fail_at(name, at, "node " + std::to_string(id) + ": parent is a leaf");
  }
  try {
    return Vocabulary(static_cast<int>(k), static_cast<int>(levels), std::move(nodes));
  } catch (const std::invalid_argument& e) {
    fail_at(name, kHeaderBytes, e.what());
  }
}

}  // namespace

std::string serialize_vocabulary(const Vocabulary& vocabulary) {
  const auto& nodes = vocabulary.nodes();
  std::string out;
  out.reserve(kHeaderBytes + nodes.size() * kRecordBytes + 8);
  out.append(kMagic, 8);
  put<uint32_t>(out, kVersion);
  put<uint32_t>(out, static_cast<uint32_t>(vocabulary.branching()));
  put<uint32_t>(out, static_cast<uint32_t>(vocabulary.levels()));
  put<uint32_t>(out, static_cast<uint32_t>(nodes.size()));
  for (size_t id = 1; id < nodes.size(); ++id) {
    put<uint32_t>(out, nodes[id].parent);
    put<uint8_t>(out, nodes[id].word != kNoWord ? 1 : 0);
    out.append(reinterpret_cast<const char*>(nodes[id].descriptor.data()), 32);
    put<double>(out, nodes[id].weight);
  }
  put<uint64_t>(out, fnv1a(out.data(), out.size()));
  return out;
}

void write_vocabulary(const std::string& path, const Vocabulary& vocabulary) {
  write_file_atomically(path, serialize_vocabulary(vocabulary));
}

Vocabulary parse_vocabulary(const std::string& bytes, const std::string& name) {
  if (bytes.size() >= 8 && std::memcmp(bytes.data(), kMagic, 8) == 0)
    return parse_binary(bytes, name);
  if (bytes.empty()) throw cubemap::FileFormatError(name, 0, "empty vocabulary file");
  return parse_dbow2_text(bytes, name);
}

Vocabulary read_vocabulary(const std::string& path) {
  return parse_vocabulary(read_whole_file(path, "vocabulary file"), path);
}

Vocabulary parse_dbow2_text(const std::string& text, const std::string& name) {
  size_t pos = 0;
  int line_number = 0;
  auto next_line = [&](std::string* line) {
    if (pos >= text.size()) return false;
    size_t end = text.find('\n', pos);
    if (end == std::string::npos) end = text.size();
    line->assign(text, pos, end - pos);
    if (!line->empty() && line->back() == '\r') line->pop_back();
    pos = end + 1;
    ++line_number;
    return true;
  };
  auto fail = [&](const std::string& problem) -> void {
    throw cubemap::FileFormatError(name, line_number, problem);
  };
  std::string line;
  if (!next_line(&line)) fail("empty vocabulary file");
  int k = 0, levels = 0, scoring = -1, weighting = -1;
  {
    std::istringstream header(line);
    std::string extra;
    if (!(header >> k >> levels >> scoring >> weighting) || (header >> extra))
      fail("expected the header 'k L scoring weighting' (DBoW2 text) or our binary format");
  }
  if (k < 2 || k > 64 || levels < 1 || levels > 10)
    fail("k must lie in [2, 64] and L in [1, 10], got " + std::to_string(k) + " and " +
         std::to_string(levels));
  if (scoring != 0) fail("scoring " + std::to_string(scoring) + " is not supported (0, L1 is)");
  if (weighting != 0)
    fail("weighting " + std::to_string(weighting) + " is not supported (0, TF-IDF is)");

  std::vector<VocabularyNode> nodes(1);
  while (next_line(&line)) {
    if (line.find_first_not_of(" \t") == std::string::npos) continue;
    const char* p = line.c_str();
    char* end = nullptr;
    auto integer = [&](long low, long high, const char* what) {
      errno = 0;
      const long v = std::strtol(p, &end, 10);
      if (end == p || errno != 0 || v < low || v > high)
        fail(std::string("expected ") + what + " in [" + std::to_string(low) + ", " +
             std::to_string(high) + "]");
      p = end;
      return v;
    };
    VocabularyNode n;
    const NodeId id = static_cast<NodeId>(nodes.size());
    n.parent = static_cast<NodeId>(integer(0, static_cast<long>(id) - 1, "the parent id"));
    if (nodes[n.parent].word != kNoWord) fail("the parent is a leaf");
    n.word = integer(0, 1, "the leaf flag") ? 0 : kNoWord;
    for (int b = 0; b < 32; ++b)
      n.descriptor[b] = static_cast<uint8_t>(integer(0, 255, "a descriptor byte"));
    errno = 0;
    n.weight = std::strtod(p, &end);
    if (end == p || errno != 0 || !std::isfinite(n.weight) || n.weight < 0)
      fail("expected the node weight (a finite number >= 0)");
    p = end;
    while (*p == ' ' || *p == '\t') ++p;
    if (*p != '\0') fail("unexpected text after the weight");
    if (nodes.size() >= kMaxNodes) fail("too many nodes");
    nodes.push_back(n);
  }
  if (nodes.size() < 2) fail("no nodes after the header");
  try {
    return Vocabulary(k, levels, std::move(nodes));
  } catch (const std::invalid_argument& e) {
    throw cubemap::FileFormatError(name, 0, e.what());
  }
}

std::string dbow2_text(const Vocabulary& vocabulary) {
  std::ostringstream out;
  out << vocabulary.branching() << ' ' << vocabulary.levels() << " 0 0\n";
  out.precision(17);
  const auto& nodes = vocabulary.nodes();
  for (size_t id = 1; id < nodes.size(); ++id) {
    out << nodes[id].parent << ' ' << (nodes[id].word != kNoWord ? 1 : 0) << ' ';
    for (uint8_t b : nodes[id].descriptor) out << static_cast<int>(b) << ' ';
    out << nodes[id].weight << '\n';
  }
  return out.str();
}

void write_dbow2_text(const std::string& path, const Vocabulary& vocabulary) {
  write_file_atomically(path, dbow2_text(vocabulary));
}

}  // namespace cubemap_slam
