// A project outside the tree, linked against the installed cubemap::cubemap.
#include <cubemap/builtin_cameras.h>
#include <cubemap/cube_face.h>
#include <cubemap/version.h>

#include <cstdio>

int main() {
  const cubemap::OcamModel camera = cubemap::lafida_cam0_camera();
  const Eigen::Vector3d ray = Eigen::Vector3d(0.4, -0.1, 1.0).normalized();
  const auto pixel = camera.project(ray);
  if (!pixel) return 1;
  const double error = (camera.unproject(*pixel) - ray).norm();
  const cubemap::CubeGeometry cube(650);
  const cubemap::FacePoint point = cube.to_face(ray);
  std::printf("cubemap %s: pixel (%.2f, %.2f), face %s, round trip %.2e\n", cubemap::version(),
              pixel->x(), pixel->y(), std::string(cubemap::face_name(point.face)).c_str(), error);
  return error < 1e-4 && point.face == cubemap::CubeFace::kFront ? 0 : 1;
}
