// The vocabulary, its files, the keyframe database and BoW-accelerated matching.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <fstream>
#include <iostream>
#include <random>
#include <set>

#include "cubemap/file_format_error.h"
#include "cubemap_slam/features/bow_matching.h"
#include "cubemap_slam/place/keyframe_database.h"
#include "cubemap_slam/place/vocabulary.h"
#include "cubemap_slam/place/vocabulary_io.h"

namespace cubemap_slam {
namespace {

OrbDescriptor random_descriptor(std::mt19937& rng) {
  OrbDescriptor d;
  for (auto& b : d) b = static_cast<uint8_t>(rng() & 0xff);
  return d;
}

/// `d` with `flips` distinct random bits flipped.
OrbDescriptor perturbed(OrbDescriptor d, int flips, std::mt19937& rng) {
  std::vector<int> bits(256);
  for (int i = 0; i < 256; ++i) bits[i] = i;
  std::shuffle(bits.begin(), bits.end(), rng);
  for (int i = 0; i < flips; ++i) d[bits[i] / 8] ^= static_cast<uint8_t>(1u << (bits[i] % 8));
  return d;
}

/// Images made of samples around `centres`: image i holds samples of the centres in its own
/// subset, so that word weights differ.
std::vector<std::vector<OrbDescriptor>> clustered_images(const std::vector<OrbDescriptor>& centres,
                                                         int images, int per_image,
                                                         std::mt19937& rng) {
  std::vector<std::vector<OrbDescriptor>> out(images);
  for (int i = 0; i < images; ++i)
    for (int n = 0; n < per_image; ++n)
      out[i].push_back(perturbed(centres[(i + n) % centres.size()], 12, rng));
  return out;
}

void expect_same_tree(const Vocabulary& a, const Vocabulary& b) {
  ASSERT_EQ(a.nodes().size(), b.nodes().size());
  EXPECT_EQ(a.num_words(), b.num_words());
  EXPECT_EQ(a.branching(), b.branching());
  EXPECT_EQ(a.levels(), b.levels());
  EXPECT_EQ(a.checksum(), b.checksum());
  for (size_t i = 0; i < a.nodes().size(); ++i) {
    EXPECT_EQ(a.nodes()[i].parent, b.nodes()[i].parent);
    EXPECT_EQ(a.nodes()[i].descriptor, b.nodes()[i].descriptor);
    EXPECT_DOUBLE_EQ(a.nodes()[i].weight, b.nodes()[i].weight);
  }
}

TEST(Vocabulary, KnownClustersBecomeWords) {
  std::mt19937 rng(5);
  std::vector<OrbDescriptor> centres;
  for (int i = 0; i < 8; ++i) centres.push_back(random_descriptor(rng));
  const auto images = clustered_images(centres, 16, 40, rng);
  VocabularyTrainingOptions options;
  options.branching = 8;
  options.levels = 1;
  const Vocabulary vocabulary = Vocabulary::train(images, options);
  ASSERT_EQ(vocabulary.num_words(), 8u);
  // Every fresh sample of a cluster falls in its cluster's word, one word per cluster.
  std::set<WordId> words;
  for (const OrbDescriptor& c : centres) {
    const WordId w = vocabulary.word_of(c.data());
    words.insert(w);
    for (int n = 0; n < 20; ++n) EXPECT_EQ(vocabulary.word_of(perturbed(c, 15, rng).data()), w);
    // The word's centre is the cluster's centre (the bitwise majority of its samples).
    const auto& node = vocabulary.nodes()[vocabulary.word_node(w)];
    int distance = 0;
    for (int b = 0; b < 32; ++b) distance += __builtin_popcount(node.descriptor[b] ^ c[b]);
    EXPECT_LE(distance, 4);
  }
  EXPECT_EQ(words.size(), 8u);
}

TEST(Vocabulary, DeeperTreesAndDeterminism) {
  std::mt19937 rng(6);
  std::vector<OrbDescriptor> centres;
  for (int i = 0; i < 60; ++i) centres.push_back(random_descriptor(rng));
  const auto images = clustered_images(centres, 30, 100, rng);
  VocabularyTrainingOptions options;
  options.branching = 4;
  options.levels = 3;
  const Vocabulary a = Vocabulary::train(images, options);
  const Vocabulary b = Vocabulary::train(images, options);
  EXPECT_EQ(serialize_vocabulary(a), serialize_vocabulary(b));  // bit for bit
  EXPECT_GT(a.num_words(), 30u);
  EXPECT_LE(a.num_words(), 64u);
  for (const auto& n : a.nodes()) EXPECT_LE(n.depth, 3);
  options.seed = 2;
  EXPECT_NE(Vocabulary::train(images, options).checksum(), a.checksum());
}

TEST(Vocabulary, AnImageScoresBestAgainstItself) {
  std::mt19937 rng(8);
  std::vector<OrbDescriptor> centres;
  for (int i = 0; i < 200; ++i) centres.push_back(random_descriptor(rng));
  std::vector<std::vector<OrbDescriptor>> images(10);
  for (int i = 0; i < 10; ++i)
    for (int n = 0; n < 150; ++n) images[i].push_back(perturbed(centres[rng() % 200], 10, rng));
  VocabularyTrainingOptions options;
  options.branching = 6;
  options.levels = 3;
  const Vocabulary vocabulary = Vocabulary::train(images, options);
  std::vector<BowVector> bows(images.size());
  for (size_t i = 0; i < images.size(); ++i) {
    vocabulary.transform(images[i][0].data(), images[i].size(), 32, &bows[i]);
    double sum = 0;
    for (const auto& e : bows[i].entries) sum += e.second;
    EXPECT_NEAR(sum, 1.0, 1e-12);
  }
  for (size_t i = 0; i < images.size(); ++i) {
    EXPECT_NEAR(Vocabulary::score(bows[i], bows[i]), 1.0, 1e-12);
    for (size_t j = 0; j < images.size(); ++j) {
      if (j == i) continue;
      EXPECT_LT(Vocabulary::score(bows[i], bows[j]), 0.8);
      EXPECT_NEAR(Vocabulary::score(bows[i], bows[j]), Vocabulary::score(bows[j], bows[i]), 1e-12);
    }
  }
  // A noisy second view of image 3 still scores best against image 3.
  std::vector<OrbDescriptor> again;
  for (const auto& d : images[3]) again.push_back(perturbed(d, 3, rng));
  BowVector query;
  vocabulary.transform(again[0].data(), again.size(), 32, &query);
  size_t best = 0;
  for (size_t j = 1; j < images.size(); ++j)
    if (Vocabulary::score(query, bows[j]) > Vocabulary::score(query, bows[best])) best = j;
  EXPECT_EQ(best, 3u);
}

class VocabularyFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    std::mt19937 rng(9);
    std::vector<OrbDescriptor> centres;
    for (int i = 0; i < 40; ++i) centres.push_back(random_descriptor(rng));
    VocabularyTrainingOptions options;
    options.branching = 5;
    options.levels = 2;
    vocabulary_ = Vocabulary::train(clustered_images(centres, 12, 60, rng), options);
  }
  Vocabulary vocabulary_;
};

TEST_F(VocabularyFiles, BinaryAndDbow2TextRoundTrips) {
  const std::string bytes = serialize_vocabulary(vocabulary_);
  expect_same_tree(parse_vocabulary(bytes, "v.cmvoc"), vocabulary_);
  const std::string text = dbow2_text(vocabulary_);
  EXPECT_EQ(text.substr(0, text.find('\n')), "5 2 0 0");
  expect_same_tree(parse_vocabulary(text, "v.txt"), vocabulary_);
  // And through files, read by content.
  const std::string dir = ::testing::TempDir();
  write_vocabulary(dir + "/v.cmvoc", vocabulary_);
  write_dbow2_text(dir + "/v.txt", vocabulary_);
  expect_same_tree(read_vocabulary(dir + "/v.cmvoc"), vocabulary_);
  expect_same_tree(read_vocabulary(dir + "/v.txt"), vocabulary_);
}

TEST(VocabularyText, ReadsAHandWrittenDbow2File) {
  // The layout of ORB-SLAM's ORBvoc.txt (written here from the format's description, not
  // taken from that file): k=2, L=2, L1 scoring, TF-IDF; two inner nodes, four leaves.
  std::string text = "2 2 0 0\n";
  auto node = [](int parent, int leaf, int fill, double weight) {
    std::string line = std::to_string(parent) + " " + std::to_string(leaf);
    for (int b = 0; b < 32; ++b) line += " " + std::to_string(fill);
    return line + "  " + std::to_string(weight) + "\n";
  };
  text += node(0, 0, 0, 0) + node(0, 0, 255, 0);
  text += node(1, 1, 0, 0.5) + node(1, 1, 15, 0.7) + node(2, 1, 240, 0.9) + node(2, 1, 255, 1.1);
  const Vocabulary v = parse_dbow2_text(text, "ORBvoc.txt");
  EXPECT_EQ(v.num_words(), 4u);
  EXPECT_EQ(v.nodes().size(), 7u);
  OrbDescriptor ones;
  ones.fill(255);
  const WordId w = v.word_of(ones.data());
  EXPECT_EQ(v.word_node(w), 6u);
  EXPECT_DOUBLE_EQ(v.nodes()[6].weight, 1.1);
  OrbDescriptor zeros{};
  EXPECT_EQ(v.word_node(v.word_of(zeros.data())), 3u);
}

std::string error_of(const std::string& bytes, const std::string& name) {
  try {
    parse_vocabulary(bytes, name);
  } catch (const cubemap::FileFormatError& e) {
    return e.what();
  }
  return "";
}

TEST_F(VocabularyFiles, DamagedTruncatedAndForeignFilesGiveOneLineErrors) {
  const std::string bytes = serialize_vocabulary(vocabulary_);
  // A flipped byte in a node.
  std::string damaged = bytes;
  damaged[200] = static_cast<char>(damaged[200] ^ 0x10);
  std::string e = error_of(damaged, "voc.cmvoc");
  EXPECT_NE(e.find("voc.cmvoc: at byte"), std::string::npos) << e;
  EXPECT_NE(e.find("checksum"), std::string::npos) << e;
  // Truncated at several places, the header included.
  for (size_t cut : {size_t{3}, size_t{10}, size_t{30}, bytes.size() / 2, bytes.size() - 1}) {
    e = error_of(bytes.substr(0, cut), "voc.cmvoc");
    EXPECT_NE(e.find("voc.cmvoc"), std::string::npos) << cut << ": " << e;
    EXPECT_EQ(e.find('\n'), std::string::npos);
  }
  EXPECT_NE(error_of(bytes.substr(0, bytes.size() / 2), "v").find("truncated"), std::string::npos);
  // A node count that would need a huge file, a wrong version.
  std::string huge = bytes;
  const uint32_t count = 50'000'000;
  std::memcpy(&huge[20], &count, 4);
  EXPECT_NE(error_of(huge, "v").find("truncated"), std::string::npos);
  std::string version = bytes;
  version[8] = 9;
  EXPECT_NE(error_of(version, "v").find("version 9"), std::string::npos);
  // Text: a foreign file, a bad header, a bad node line (named by its line).
  EXPECT_NE(error_of("\x89PNG\r\n", "x.png").find("x.png:1:"), std::string::npos);
  EXPECT_NE(error_of("10 6 1 0\n", "v.txt").find("scoring"), std::string::npos);
  std::string text = dbow2_text(vocabulary_);
  const size_t third = text.find('\n', text.find('\n', text.find('\n') + 1) + 1);
  text.insert(third + 1, "0 1 12 13\n");
  e = error_of(text, "v.txt");
  EXPECT_NE(e.find("v.txt:4:"), std::string::npos) << e;
  EXPECT_NE(error_of("", "empty.txt").find("empty"), std::string::npos);
  // A missing file.
  try {
    read_vocabulary("/nonexistent/voc.cmvoc");
    ADD_FAILURE();
  } catch (const cubemap::FileFormatError& err) {
    EXPECT_NE(std::string(err.what()).find("/nonexistent/voc.cmvoc"), std::string::npos);
  }
}

TEST(VocabularyFilesShipped, TheDefaultVocabularyHasTenThousandWordsInFourLevels) {
  const auto start = std::chrono::steady_clock::now();
  const Vocabulary v = read_vocabulary(CUBEMAP_DEFAULT_VOCABULARY);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_GT(v.num_words(), 9000u);
  EXPECT_EQ(v.branching(), 10);
  EXPECT_EQ(v.levels(), 4);
  std::cout << "default vocabulary: " << v.num_words() << " words, read in " << 1e3 * seconds
            << " ms\n";
}

/// Features of `n` keypoints with the given descriptors, all on face 0 along a row.
std::shared_ptr<FrameFeatures> features_of(const std::vector<OrbDescriptor>& descriptors,
                                           float angle = 0.0f) {
  std::vector<FaceKeypoint> keypoints(descriptors.size());
  cv::Mat d(static_cast<int>(descriptors.size()), 32, CV_8UC1);
  for (size_t i = 0; i < descriptors.size(); ++i) {
    keypoints[i].pixel = Eigen::Vector2d(10.0 + i % 300, 10.0 + i / 300);
    keypoints[i].angle = angle;
    std::memcpy(d.ptr(static_cast<int>(i)), descriptors[i].data(), 32);
  }
  return std::make_shared<FrameFeatures>(keypoints, d, 6, 418);
}

TEST(BowMatching, FindsTheSameFeaturesUnderTheSameNodes) {
  std::mt19937 rng(11);
  std::vector<OrbDescriptor> centres;
  for (int i = 0; i < 300; ++i) centres.push_back(random_descriptor(rng));
  VocabularyTrainingOptions options;
  options.branching = 6;
  options.levels = 3;
  const Vocabulary vocabulary = Vocabulary::train(clustered_images(centres, 20, 150, rng), options);
  // Frame a: 200 features; frame b: the same features slightly perturbed, shuffled.
  std::vector<OrbDescriptor> a_desc(centres.begin(), centres.begin() + 200), b_desc;
  std::vector<size_t> order(200);
  for (size_t i = 0; i < 200; ++i) order[i] = i;
  std::shuffle(order.begin(), order.end(), rng);
  for (size_t i : order) b_desc.push_back(perturbed(a_desc[i], 4, rng));
  const auto a = features_of(a_desc), b = features_of(b_desc, 10.0f);
  const KeyframeWords wa = words_of(vocabulary, *a), wb = words_of(vocabulary, *b);
  const auto matches = match_by_words(*a, wa.features, {}, *b, wb.features, {});
  size_t right = 0;
  for (const auto& [i, j] : matches) right += order[j] == i;
  EXPECT_EQ(right, matches.size());  // no wrong match
  EXPECT_GE(matches.size(), 170u);   // most found (a few fall under other nodes)
  // Only the features allowed take part.
  std::vector<char> use_a(200, 0);
  for (size_t i = 0; i < 50; ++i) use_a[i] = 1;
  for (const auto& [i, j] : match_by_words(*a, wa.features, use_a, *b, wb.features, {}))
    EXPECT_LT(i, 50u);
}

/// `n` random cluster centres and a small vocabulary (8 branches, 3 levels) trained on images
/// sampling them.
Vocabulary vocabulary_of_centres(int n, std::mt19937& rng, std::vector<OrbDescriptor>* centres) {
  for (int i = 0; i < n; ++i) centres->push_back(random_descriptor(rng));
  VocabularyTrainingOptions options;
  options.branching = 8;
  options.levels = 3;
  return Vocabulary::train(clustered_images(*centres, 40, 200, rng), options);
}

TEST(KeyframeDatabase, ProposesTheKeyframeOfTheSamePlaceAndForgetsErasedOnes) {
  std::mt19937 rng(12);
  std::vector<OrbDescriptor> centres;
  const Vocabulary vocabulary = vocabulary_of_centres(400, rng, &centres);
  // Eight places, each a keyframe whose features sample a different set of centres.
  Map map;
  KeyframeDatabase database(vocabulary);
  std::vector<std::vector<OrbDescriptor>> places(8);
  for (int p = 0; p < 8; ++p) {
    for (int n = 0; n < 150; ++n)
      places[p].push_back(perturbed(centres[(p * 50 + n) % 400], 6, rng));
    const auto features = features_of(places[p]);
    const KeyFrameId kf = map.add_keyframe(p, p, cubemap::Rigid3d(), features);
    database.add_keyframe(kf, *features);
  }
  EXPECT_EQ(database.size(), 8u);
  for (int p = 0; p < 8; ++p) {
    std::vector<OrbDescriptor> view;
    for (const auto& d : places[p]) view.push_back(perturbed(d, 3, rng));
    const KeyframeWords query = words_of(vocabulary, *features_of(view));
    const auto candidates = database.relocalization_candidates(query.bow, map);
    ASSERT_FALSE(candidates.empty());
    EXPECT_EQ(candidates.front().keyframe, static_cast<KeyFrameId>(p));
  }
  // Erased from the database, or gone from the map: never proposed again.
  std::vector<OrbDescriptor> view;
  for (const auto& d : places[2]) view.push_back(perturbed(d, 3, rng));
  const KeyframeWords query = words_of(vocabulary, *features_of(view));
  database.erase(2);
  map.remove_keyframe(3);
  for (const auto& c : database.relocalization_candidates(query.bow, map)) {
    EXPECT_NE(c.keyframe, 2u);
    EXPECT_NE(c.keyframe, 3u);
  }
  EXPECT_EQ(database.words(2), nullptr);
  EXPECT_NE(database.words(4), nullptr);
  database.clear();
  EXPECT_EQ(database.size(), 0u);
  EXPECT_TRUE(database.relocalization_candidates(query.bow, map).empty());
}

TEST(KeyframeDatabase, UnindexedWordsServeMatchingButNoQuery) {
  std::mt19937 rng(13);
  std::vector<OrbDescriptor> centres;
  const Vocabulary vocabulary = vocabulary_of_centres(200, rng, &centres);
  Map map;
  KeyframeDatabase database(vocabulary);
  std::vector<OrbDescriptor> place;
  for (int n = 0; n < 150; ++n) place.push_back(perturbed(centres[n], 6, rng));
  const auto features = features_of(place);
  const KeyFrameId a = map.add_keyframe(0, 0, cubemap::Rigid3d(), features);
  const KeyFrameId b = map.add_keyframe(1, 1, cubemap::Rigid3d(), features);
  database.add_keyframe(a, *features);
  database.add_unindexed(words_of(vocabulary, *features, b));
  EXPECT_EQ(database.size(), 1u);  // the indexed one
  ASSERT_NE(database.words(b), nullptr);
  EXPECT_EQ(database.words(b)->bow.entries, database.words(a)->bow.entries);
  const KeyframeWords query = words_of(vocabulary, *features);
  const auto proposed = [&] {
    std::vector<KeyFrameId> ids;
    for (const auto& c : database.relocalization_candidates(query.bow, map))
      ids.push_back(c.keyframe);
    return ids;
  };
  EXPECT_EQ(proposed(), std::vector<KeyFrameId>{a});
  // An indexed entry made unindexed leaves the inverted file; and back.
  database.add_unindexed(words_of(vocabulary, *features, a));
  EXPECT_TRUE(proposed().empty());
  EXPECT_EQ(database.size(), 0u);
  database.add_keyframe(b, *features);
  EXPECT_EQ(proposed(), std::vector<KeyFrameId>{b});
  database.erase(a);
  EXPECT_EQ(database.words(a), nullptr);
  database.add_unindexed(words_of(vocabulary, *features, a));
  database.clear();
  EXPECT_EQ(database.words(a), nullptr);
  EXPECT_EQ(database.words(b), nullptr);
}

}  // namespace
}  // namespace cubemap_slam
