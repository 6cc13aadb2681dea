// report_test.sh's and viewer_test.sh's helper: what a screenshot shows in given boxes.
//   screenshot_check PNG LAYOUT MIN_PIXELS: LAYOUT has one box per line, "id x y width height"
//     (image pixels). A box passes when at least MIN_PIXELS of its pixels are drawn in colour
//     (channels apart by 60 or more: data, not axes, grid or text, which are grey) or, in a
//     box whose median is dark (a 3D view), brighter than the median by 40. Prints each box's
//     count; exit 1 when a box fails or lies off the image.
#include <algorithm>
#include <fstream>
#include <iostream>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <sstream>
#include <string>
#include <vector>

int main(int argc, char** argv) {
  if (argc != 4) {
    std::cerr << "usage: screenshot_check PNG LAYOUT MIN_PIXELS\n";
    return 2;
  }
  const cv::Mat image = cv::imread(argv[1], cv::IMREAD_COLOR);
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
    ok = ok && drawn >= min_pixels;
  }
  if (boxes == 0) {
    std::cerr << argv[2] << ": no boxes\n";
    return 1;
  }
  return ok ? 0 : 1;
}
