// report_test.sh's and viewer_test.sh's helper: what a screenshot shows in given boxes.
//   screenshot_check IMAGE LAYOUT MIN_PIXELS [PNG_OUT]: IMAGE is a PNG, or an X window dump
//     (XWD, what Xvfb -fbdir keeps of its screen; PNG_OUT then gets it as a PNG).
//     LAYOUT has one box per line, "id x y width height [min_pixels]"
//     (image pixels). A box passes when at least MIN_PIXELS of its pixels are drawn in colour
//     (channels apart by 60 or more: data, not axes, grid or text, which are grey) or, in a
//     box whose median is dark (a 3D view), brighter than the median by 40. Prints each box's
//     count; exit 1 when a box fails or lies off the image.
#include <algorithm>
#include <cstdint>
#include <fstream>
#include <iostream>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <sstream>
#include <string>
#include <vector>

namespace {

/// A 24- or 32-bit TrueColor XWD file (X11's xwd format: a header of 25 32-bit fields, the
/// window name, the colour map, then the rows); empty when it is not one.
cv::Mat read_xwd(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (bytes.size() < 100) return {};
  const auto field = [&](int i, bool big) {
    const auto* b = reinterpret_cast<const uint8_t*>(bytes.data()) + 4 * i;
    return big ? (uint32_t{b[0]} << 24 | uint32_t{b[1]} << 16 | uint32_t{b[2]} << 8 | b[3])
               : (uint32_t{b[3]} << 24 | uint32_t{b[2]} << 16 | uint32_t{b[1]} << 8 | b[0]);
  };
  const bool big = field(1, true) == 7;  // file_version
  if (!big && field(1, false) != 7) return {};
  const uint32_t header = field(0, big), width = field(4, big), height = field(5, big);
  const uint32_t byte_order = field(7, big), bits = field(11, big), line = field(12, big);
  const uint32_t red_mask = field(14, big), colours = field(19, big);
  const size_t start = header + 12ull * colours;
  if ((bits != 32 && bits != 24) || width == 0 || height == 0 ||
      start + static_cast<size_t>(line) * height > bytes.size())
    return {};
  cv::Mat image(static_cast<int>(height), static_cast<int>(width), CV_8UC3);
  const int step = static_cast<int>(bits / 8);
  for (uint32_t y = 0; y < height; ++y) {
    const auto* row = reinterpret_cast<const uint8_t*>(bytes.data()) + start + size_t{line} * y;
    for (uint32_t x = 0; x < width; ++x) {
      const uint8_t* p = row + step * x;
      uint32_t v = 0;
      for (int k = 0; k < step; ++k)
        v |= uint32_t{p[k]} << (byte_order == 0 ? 8 * k : 8 * (step - 1 - k));
      const bool red_high = red_mask == 0xff0000u;
      const uint8_t r = red_high ? (v >> 16) & 0xff : v & 0xff, g = (v >> 8) & 0xff,
                    b = red_high ? v & 0xff : (v >> 16) & 0xff;
      image.at<cv::Vec3b>(static_cast<int>(y), static_cast<int>(x)) = cv::Vec3b(b, g, r);
    }
  }
  return image;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 4 && argc != 5) {
    std::cerr << "usage: screenshot_check IMAGE LAYOUT MIN_PIXELS [PNG_OUT]\n";
    return 2;
  }
  cv::Mat image = read_xwd(argv[1]);
  if (image.empty()) image = cv::imread(argv[1], cv::IMREAD_COLOR);
  if (argc == 5 && !image.empty()) cv::imwrite(argv[4], image);
  if (image.empty()) {
    std::cerr << argv[1] << ": cannot read the image\n";
    return 1;
  }
  std::ifstream layout(argv[2]);
  const int min_pixels = std::stoi(argv[3]);
  std::string line;
  bool ok = true;
  int boxes = 0;
  while (std::getline(layout, line)) {
    std::istringstream fields(line);
    std::string id;
    cv::Rect box;
    if (!(fields >> id >> box.x >> box.y >> box.width >> box.height)) continue;
    int box_min = min_pixels;
    fields >> box_min;  // its own minimum, when given
    ++boxes;
    if ((box & cv::Rect(0, 0, image.cols, image.rows)) != box) {
      std::cout << id << ": off the image\n";
      ok = false;
      continue;
    }
    const cv::Mat area = image(box);
    std::vector<uint8_t> luma;
    for (int y = 0; y < area.rows; ++y)
      for (int x = 0; x < area.cols; ++x) {
        const cv::Vec3b p = area.at<cv::Vec3b>(y, x);
        luma.push_back(static_cast<uint8_t>((p[0] + p[1] + p[2]) / 3));
      }
    std::nth_element(luma.begin(), luma.begin() + luma.size() / 2, luma.end());
    const int median = luma[luma.size() / 2];
    int drawn = 0;
    for (int y = 0; y < area.rows; ++y)
      for (int x = 0; x < area.cols; ++x) {
        const cv::Vec3b p = area.at<cv::Vec3b>(y, x);
        const int spread = std::max({p[0], p[1], p[2]}) - std::min({p[0], p[1], p[2]});
        const int brightness = (p[0] + p[1] + p[2]) / 3;
        drawn += spread >= 60 || (median < 80 && brightness > median + 40);
      }
    std::cout << id << ": " << drawn << " drawn pixels\n";
    ok = ok && drawn >= box_min;
  }
  if (boxes == 0) {
    std::cerr << argv[2] << ": no boxes\n";
    return 1;
  }
  return ok ? 0 : 1;
}
