// calib_results.txt all the way to a camera, as read_ocam_model reads it (the model checks
// the polynomial, derives the field of view, fits an inverse polynomial where the file's is
// poor), then a few rays projected and lifted back. Slower than the parsers alone.
#include <sstream>

#include "cubemap/ocam_io.h"
#include "fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  cubemap_fuzz::expect_parse_or_reject([&] {
    std::istringstream in(cubemap_fuzz::as_text(data, size));
    const cubemap::OcamModel camera(cubemap::parse_ocam_calib_txt(in, "fuzz"));
    Eigen::Vector2d pixel;
    for (const Eigen::Vector3d ray : {Eigen::Vector3d(0, 0, 1), Eigen::Vector3d(1, 0, 0.1),
                                      Eigen::Vector3d(0, -1, -0.2)})
      if (camera.project(ray, &pixel)) (void)camera.unproject(pixel);
  });
  return 0;
}
