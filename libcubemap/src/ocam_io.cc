#include "cubemap/ocam_io.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iomanip>
#include <sstream>
#include <vector>

#include "cubemap/file_format_error.h"
#include "cubemap/key_value_file.h"

namespace cubemap {
namespace {

constexpr double kDegenerateAffine = 1e-9;

struct DataLine {
  int line = 0;
  std::vector<std::string> tokens;
};

constexpr const char* kFovComment = "#field of view (degrees):";

class TxtParser {
 public:
  TxtParser(std::istream& in, std::string name) : name_(std::move(name)) {
    std::string raw;
    int number = 0;
    while (std::getline(in, raw)) {
      ++number;
      if (raw.rfind(kFovComment, 0) == 0) {
        fov_line_ = number;
        fov_text_ = raw.substr(std::string(kFovComment).size());
        continue;
      }
      std::istringstream words(raw);
      DataLine data{number, {}};
      std::string token;
      while (words >> token) data.tokens.push_back(token);
      if (data.tokens.empty() || data.tokens[0][0] == '#') continue;
      lines_.push_back(std::move(data));
    }
    last_line_ = number;
  }

  const DataLine& section(size_t index, const std::string& what) const {
    if (index >= lines_.size()) {
      throw FileFormatError(name_, last_line_,
                            "missing section '" + what + "' (the file ends here)");
    }
    return lines_[index];
  }

  double number(const DataLine& data, size_t i, const std::string& what) const {
    const std::string& text = data.tokens[i];
    errno = 0;
    char* end = nullptr;
    const double value = std::strtod(text.c_str(), &end);
    if (*end != '\0' || errno == ERANGE || !std::isfinite(value)) {
      throw FileFormatError(name_, data.line, what + ": '" + text + "' is not a number");
    }
    return value;
  }

  std::vector<double> polynomial(size_t index, const std::string& what) const {
    const DataLine& data = section(index, what);
    const double count = number(data, 0, what + " count");
    if (count < 0 || count != std::floor(count) || count > 64) {
      throw FileFormatError(
          name_, data.line,
          what + ": the count '" + data.tokens[0] + "' is not a valid number of coefficients");
    }
    const size_t n = static_cast<size_t>(count);
    if (data.tokens.size() - 1 != n) {
      throw FileFormatError(name_, data.line,
                            what + ": expected " + std::to_string(n) +
                                " coefficients after the count, found " +
                                std::to_string(data.tokens.size() - 1));
    }
    std::vector<double> coeffs;
    for (size_t i = 1; i <= n; ++i) coeffs.push_back(number(data, i, what));
    return coeffs;
  }

  std::vector<double> numbers(size_t index, size_t expected, const std::string& what) const {
    const DataLine& data = section(index, what);
    if (data.tokens.size() != expected) {
      throw FileFormatError(name_, data.line,
                            what + ": expected " + std::to_string(expected) + " numbers, found " +
                                std::to_string(data.tokens.size()));
    }
    std::vector<double> values;
    for (size_t i = 0; i < expected; ++i) values.push_back(number(data, i, what));
    return values;
  }

  size_t section_count() const { return lines_.size(); }
  int fov_line() const { return fov_line_; }
  const std::string& fov_text() const { return fov_text_; }
  int line_of(size_t index) const { return lines_[index].line; }
  const std::string& name() const { return name_; }

 private:
  std::string name_;
  std::vector<DataLine> lines_;
  int last_line_ = 0;
  int fov_line_ = 0;
  std::string fov_text_;
};

std::vector<double> negated(std::vector<double> coeffs) {
  for (double& c : coeffs) c = -c;
  return coeffs;
}

// The toolbox's inverse polynomial takes theta = atan(Z / r) with Z backwards, i.e. -alpha.
std::vector<double> alternate_signs(std::vector<double> coeffs) {
  for (size_t i = 1; i < coeffs.size(); i += 2) coeffs[i] = -coeffs[i];
  return coeffs;
}

void check_size(const std::string& name, int line, double width, double height) {
  if (width <= 0 || height <= 0 || width != std::floor(width) || height != std::floor(height) ||
      width > kMaxOcamImageSide || height > kMaxOcamImageSide) {
    std::ostringstream msg;
    msg << "image size must be positive whole numbers up to " << kMaxOcamImageSide << ", got width "
        << width << " and height " << height;
    throw FileFormatError(name, line, msg.str());
  }
}

}  // namespace

OcamParams parse_ocam_calib_txt(std::istream& in, const std::string& name) {
  TxtParser parser(in, name);
  OcamParams params;
  const std::vector<double> pol = parser.polynomial(0, "direct polynomial (pol)");
  if (pol.empty()) {
    throw FileFormatError(name, parser.line_of(0), "direct polynomial (pol): no coefficients");
  }
  const std::vector<double> invpol = parser.polynomial(1, "inverse polynomial (invpol)");
  const std::vector<double> center = parser.numbers(2, 2, "centre (row column)");
  const std::vector<double> affine = parser.numbers(3, 3, "affine parameters (c d e)");
  const std::vector<double> size = parser.numbers(4, 2, "image size (height width)");
  if (parser.section_count() > 5) {
    throw FileFormatError(name, parser.line_of(5), "unexpected data after the image size");
  }
  const double c = affine[0], d = affine[1], e = affine[2];
  if (std::abs(c - d * e) < kDegenerateAffine) {
    std::ostringstream msg;
    msg << "affine parameters (c d e): degenerate, c - d*e = " << (c - d * e);
    throw FileFormatError(name, parser.line_of(3), msg.str());
  }
  check_size(name, parser.line_of(4), size[1], size[0]);

  params.unproject_poly = negated(pol);
  params.project_poly = alternate_signs(invpol);
  params.center = Eigen::Vector2d(center[1], center[0]);
  params.affine << 1.0, e, d, c;
  params.height = static_cast<int>(size[0]);
  params.width = static_cast<int>(size[1]);
  if (parser.fov_line() > 0) {
    std::istringstream words(parser.fov_text());
    double fov = 0.0;
    std::string rest;
    if (!(words >> fov) || (words >> rest) || !(fov > 0.0 && fov <= 360.0)) {
      throw FileFormatError(name, parser.fov_line(),
                            "field of view: expected one number of degrees in (0, 360]");
    }
    params.max_angle = fov * M_PI / 360.0;
  }
  return params;
}

OcamParams parse_cubemapslam_yaml(const std::string& text, const std::string& name) {
  const KeyValueFile file = KeyValueFile::parse(text, name);
  auto coefficients = [&](const std::string& prefix, const std::string& count_key) {
    std::vector<double> coeffs;
    if (const auto count = file.find_int(count_key)) {
      if (*count < 0) {
        throw FileFormatError(name, file.line_of(count_key),
                              "key '" + count_key + "': must not be negative");
      }
      for (int i = 0; i < *count; ++i)
        coeffs.push_back(file.get_double(prefix + std::to_string(i)));
    } else {
      for (int i = 0; file.has(prefix + std::to_string(i)); ++i) {
        coeffs.push_back(file.get_double(prefix + std::to_string(i)));
      }
    }
    return coeffs;
  };
  OcamParams params;
  const int width = file.get_int("Camera.Iw");
  const int height = file.get_int("Camera.Ih");
  check_size(name, file.line_of(width <= 0 ? "Camera.Iw" : "Camera.Ih"), width, height);
  const std::vector<double> pol = coefficients("Camera.a", "Camera.nrpol");
  if (pol.empty()) throw FileFormatError(name, 0, "no direct polynomial (Camera.a0 ...)");
  const std::vector<double> invpol = coefficients("Camera.pol", "Camera.nrinvpol");
  const double c = file.get_double("Camera.c");
  const double d = file.get_double("Camera.d");
  const double e = file.get_double("Camera.e");
  if (std::abs(c - d * e) < kDegenerateAffine) {
    throw FileFormatError(name, file.line_of("Camera.c"),
                          "degenerate affine parameters: c - d*e is about 0");
  }
  params.width = width;
  params.height = height;
  params.unproject_poly = negated(pol);
  params.project_poly = alternate_signs(invpol);
  params.center = Eigen::Vector2d(file.get_double("Camera.u0"), file.get_double("Camera.v0"));
  params.affine << c, d, e, 1.0;
  if (const auto fov = file.find_double("Camera.fov")) {
    if (*fov <= 0 || *fov > 360) {
      throw FileFormatError(name, file.line_of("Camera.fov"),
                            "key 'Camera.fov': must lie in (0, 360] degrees");
    }
    params.max_angle = *fov * M_PI / 360.0;
  }
  return params;
}

OcamModel read_ocam_model(const std::string& path, double fov_degrees) {
  std::ifstream in(path);
  if (!in) throw FileFormatError(path, 0, "cannot open the camera file");
  const auto dot = path.find_last_of('.');
  const std::string ext = dot == std::string::npos ? "" : path.substr(dot);
  OcamParams params;
  if (ext == ".yaml" || ext == ".yml") {
    std::stringstream buffer;
    buffer << in.rdbuf();
    params = parse_cubemapslam_yaml(buffer.str(), path);
  } else {
    params = parse_ocam_calib_txt(in, path);
  }
  if (fov_degrees > 0.0) params.max_angle = fov_degrees * M_PI / 360.0;
  try {
    return OcamModel(params);
  } catch (const std::invalid_argument& e) {
    throw FileFormatError(path, 0, e.what());
  }
}

void write_ocam_calib_txt(const OcamModel& model, std::ostream& out) {
  const OcamParams& p = model.params();
  if (std::abs(p.affine(0, 0) - 1.0) > 1e-12) {
    throw std::invalid_argument(
        "this camera's affine matrix has no calib_results.txt form (it is not [1 e; d c])");
  }
  const std::vector<double> pol = negated(p.unproject_poly);
  const std::vector<double> invpol = alternate_signs(p.project_poly);
  out << std::setprecision(15);
  out << "#polynomial coefficients for the DIRECT mapping function (ocam_model.ss in MATLAB). "
         "These are used by cam2world\n\n"
      << pol.size();
  for (double c : pol) out << ' ' << c;
  out << "\n\n#polynomial coefficients for the inverse mapping function (ocam_model.invpol in "
         "MATLAB). These are used by world2cam\n\n"
      << invpol.size();
  for (double c : invpol) out << ' ' << c;
  // affine = [1 e; d c] in (column, row) order.
  out << "\n\n#center: \"row\" and \"column\", starting from 0 (C convention)\n\n"
      << p.center.y() << ' ' << p.center.x() << "\n\n#affine parameters \"c\", \"d\", \"e\"\n\n"
      << p.affine(1, 1) << ' ' << p.affine(1, 0) << ' ' << p.affine(0, 1)
      << "\n\n#image size: \"height\" and \"width\"\n\n"
      << p.height << ' ' << p.width << "\n\n"
      << kFovComment << ' ' << model.fov_degrees() << "\n";
}

}  // namespace cubemap
