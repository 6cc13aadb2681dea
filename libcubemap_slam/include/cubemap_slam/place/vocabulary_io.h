#pragma once

#include <string>

#include "cubemap_slam/place/vocabulary.h"

namespace cubemap_slam {

/// Our binary vocabulary format (version 1, little-endian):
///   "CMVOCAB\0", u32 version, u32 k, u32 L, u32 node count N (root included),
///   N - 1 records {u32 parent, u8 is_leaf, 32 descriptor bytes, f64 weight} for nodes
///   1..N-1 in id order, then u64 FNV-1a of every byte before it.
/// Written atomically. Reading checks the size, the checksum and the tree; every error is a
/// cubemap::FileFormatError "<file>: at byte B: <problem>".
void write_vocabulary(const std::string& path, const Vocabulary& vocabulary);
std::string serialize_vocabulary(const Vocabulary& vocabulary);

/// Reads a vocabulary in our binary format or in DBoW2's text format (told apart by the
/// first bytes).
Vocabulary read_vocabulary(const std::string& path);
/// The same from the bytes of a file named `name` (for messages).
Vocabulary parse_vocabulary(const std::string& bytes, const std::string& name);

/// DBoW2's text format (ORB-SLAM's ORBvoc.txt): a first line "k L scoring weighting", then
/// one line per node after the root, in id order: "parent is_leaf d0 ... d31 weight" with
/// the 32 descriptor bytes in decimal. Only L1 scoring (0) with TF-IDF weighting (0) is
/// accepted, the combination ORB-SLAM uses. Errors name the file and line.
Vocabulary parse_dbow2_text(const std::string& text, const std::string& name);
std::string dbow2_text(const Vocabulary& vocabulary);
void write_dbow2_text(const std::string& path, const Vocabulary& vocabulary);

}  // namespace cubemap_slam
