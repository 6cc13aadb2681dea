// faults_test.sh's helper.
//   fault_kit inject DATASET_FOLDER: damages a rendered dataset (at least 140 frames at a
//     steady rate) the way recordings get damaged, at fixed frames:
//   20 cut short (the first half of its PNG)   45 the previous frame's timestamp again
//   25 an empty file                           50 a timestamp before the previous one
//   30 missing                                 55 noise
//   35 half the size                           70 on: 2 s of black frames
//   40 colour (BGR) instead of gray
//   fault_kit stats STATS_JSON: parses a run's stats.json (exit 1 if it is not valid JSON)
//     and prints its frame count, then "frame state" per frame.
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace {

int print_stats(const std::string& file) {
  std::ifstream in(file);
  nlohmann::json stats;
  try {
    stats = nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    std::cerr << "fault_kit: " << file << ": " << e.what() << "\n";
    return 1;
  }
  const nlohmann::json& frames = stats.at("per_frame");
  std::cout << frames.size() << "\n";
  for (const nlohmann::json& f : frames)
    std::cout << f.at("index").get<long>() << ' ' << f.at("state").get<std::string>() << "\n";
  return 0;
}

int inject(const fs::path& folder) {
  std::ifstream list_in(folder / "images.txt");
  std::vector<std::string> comments;
  std::vector<std::pair<double, std::string>> frames;
  for (std::string line; std::getline(list_in, line);) {
    if (line.empty() || line[0] == '#') {
      comments.push_back(line);
      continue;
    }
    std::istringstream fields(line);
    double t = 0;
    std::string image;
    fields >> t >> image;
    frames.emplace_back(t, image);
  }
  if (frames.size() < 140) {
    std::cerr << "fault_kit: " << folder << " has " << frames.size() << " frames, needs 140\n";
    return 1;
  }
  const auto path = [&](size_t i) { return folder / frames[i].second; };
  const cv::Mat sample = cv::imread(path(0).string(), cv::IMREAD_GRAYSCALE);

  std::ifstream whole(path(20), std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(whole)), std::istreambuf_iterator<char>());
  std::ofstream(path(20), std::ios::binary | std::ios::trunc) << bytes.substr(0, bytes.size() / 2);
  std::ofstream(path(25), std::ios::binary | std::ios::trunc);
  fs::remove(path(30));
  cv::Mat half;
  cv::resize(cv::imread(path(35).string(), cv::IMREAD_GRAYSCALE), half, sample.size() / 2);
  cv::imwrite(path(35).string(), half);
  cv::Mat colour;
  cv::cvtColor(cv::imread(path(40).string(), cv::IMREAD_GRAYSCALE), colour, cv::COLOR_GRAY2BGR);
  cv::imwrite(path(40).string(), colour);
  frames[45].first = frames[44].first;
  frames[50].first = frames[49].first - 0.01;
  cv::Mat noise(sample.size(), CV_8UC1);
  cv::randu(noise, 0, 256);
  cv::imwrite(path(55).string(), noise);
  const double rate = 1.0 / (frames[1].first - frames[0].first);
  const cv::Mat black = cv::Mat::zeros(sample.size(), CV_8UC1);
  for (size_t i = 70; i < 70 + static_cast<size_t>(2.0 * rate + 0.5) && i < frames.size(); ++i)
    cv::imwrite(path(i).string(), black);

  std::ofstream list_out(folder / "images.txt", std::ios::trunc);
  for (const std::string& c : comments) list_out << c << '\n';
  list_out.precision(9);
  for (const auto& [t, image] : frames) list_out << std::fixed << t << ' ' << image << '\n';
  return list_out ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string what = argc == 3 ? argv[1] : "";
  if (what == "inject") return inject(argv[2]);
  if (what == "stats") return print_stats(argv[2]);
  std::cerr << "usage: fault_kit inject DATASET_FOLDER | fault_kit stats STATS_JSON\n";
  return 2;
}
