// video_test.sh's helper: makes the videos `cubemap_slam run --video` is tested on.
//   video_kit write DATASET_FOLDER OUT.avi FPS [WIDTHxHEIGHT]: the dataset's frames, in the
//     order of its images.txt, as Motion-JPEG (OpenCV's own encoder: no codec library
//     needed), each frame resized when a size is given.
//   video_kit cut IN OUT: the first half of IN's bytes (a recording cut short).
#include <fstream>
#include <iostream>
#include <iterator>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <sstream>
#include <string>

namespace {

int write_video(const std::string& folder, const std::string& out, double fps,
                const std::string& size_text) {
  std::ifstream list(folder + "/images.txt");
  if (!list) {
    std::cerr << "video_kit: " << folder << "/images.txt: cannot open\n";
    return 1;
  }
  cv::Size size;
  if (!size_text.empty() && std::sscanf(size_text.c_str(), "%dx%d", &size.width, &size.height) != 2) {
    std::cerr << "video_kit: " << size_text << ": expected WIDTHxHEIGHT\n";
    return 1;
  }
  cv::VideoWriter writer;
  int frames = 0;
  for (std::string line; std::getline(list, line);) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream fields(line);
    double t = 0;
    std::string image;
    fields >> t >> image;
    cv::Mat gray = cv::imread(folder + "/" + image, cv::IMREAD_GRAYSCALE);
    if (gray.empty()) {
      std::cerr << "video_kit: " << image << ": cannot read\n";
      return 1;
    }
    if (size.width > 0) cv::resize(gray, gray, size, 0, 0, cv::INTER_AREA);
    cv::Mat colour;  // what a camera's video holds
    cv::cvtColor(gray, colour, cv::COLOR_GRAY2BGR);
    if (!writer.isOpened() &&
        !writer.open(out, cv::CAP_OPENCV_MJPEG, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), fps,
                     colour.size(), {cv::VIDEOWRITER_PROP_QUALITY, 95})) {
      std::cerr << "video_kit: " << out << ": cannot write a Motion-JPEG video\n";
      return 1;
    }
    writer.write(colour);
    ++frames;
  }
  std::cout << frames << "\n";
  return frames > 0 ? 0 : 1;
}

int cut(const std::string& in, const std::string& out) {
  std::ifstream whole(in, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(whole)), std::istreambuf_iterator<char>());
  std::ofstream(out, std::ios::binary | std::ios::trunc) << bytes.substr(0, bytes.size() / 2);
  return bytes.empty() ? 1 : 0;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string command = argc > 1 ? argv[1] : "";
  if (command == "write" && (argc == 5 || argc == 6))
    return write_video(argv[2], argv[3], std::stod(argv[4]), argc == 6 ? argv[5] : "");
  if (command == "cut" && argc == 4) return cut(argv[2], argv[3]);
  std::cerr << "usage: video_kit write DATASET OUT.avi FPS [WxH] | video_kit cut IN OUT\n";
  return 2;
}
