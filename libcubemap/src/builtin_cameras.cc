#include "cubemap/builtin_cameras.h"

#include <sstream>

#include "cubemap/ocam_io.h"

namespace cubemap {

OcamModel lafida_cam0_camera() {
  // calib_results.txt of Lafida cam0, in OCamCalib's own row-first form.
  static const char* kCalibResults =
      "5 -209.200757992065 0.0 0.00213741670953883 -4.2203617319086e-06 1.77146086919594e-08\n"
      "12 293.667187375663 149.982043337335 -10.448650568161 28.2295300683376 7.13365723186292 "
      "0.056303218962532 10.4144677485333 0.166354960773665 -5.86858687381081 1.18165998645705 "
      "3.1108311354746 0.810799620714366\n"
      "243.494438476351 392.219508388648\n"
      "0.999626131079017 -0.0034775192597376 0.00385134991673147\n"
      "480 754\n";
  std::istringstream in(kCalibResults);
  OcamParams params = parse_ocam_calib_txt(in, "builtin:lafida_cam0");
  params.max_angle = 95.0 * M_PI / 180.0;
  return OcamModel(params);
}

}  // namespace cubemap
