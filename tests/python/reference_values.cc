// The C++ results the Python tests compare the module's against: reads a JSON request
// (camera files, rays, pixels, a relative pose, bearing correspondences, metrics), writes the
// library's answers as JSON on stdout. null stands for a ray or pixel the camera does not see.
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>

#include "cubemap/bearing_correspondence.h"
#include "cubemap/camera_models/camera_file.h"
#include "cubemap/essential_estimation.h"
#include "cubemap/inlier_metrics.h"

namespace {

using nlohmann::json;

Eigen::Vector3d vector3(const json& j) { return Eigen::Vector3d(j[0], j[1], j[2]); }

json camera_answers(const cubemap::CameraModel& camera, const json& request) {
  json project = json::array(), unproject = json::array();
  for (const json& r : request["rays"]) {
    Eigen::Vector2d pixel;
    project.push_back(cubemap::project(camera, vector3(r), &pixel) ? json{pixel.x(), pixel.y()}
                                                                   : json(nullptr));
  }
  for (const json& p : request["pixels"]) {
    Eigen::Vector3d ray;
    const bool seen = cubemap::unproject(camera, Eigen::Vector2d(p[0], p[1]), &ray) &&
                      cubemap::in_field_of_view(camera, ray);
    unproject.push_back(seen ? json{ray.x(), ray.y(), ray.z()} : json(nullptr));
  }
  return {{"model", std::string(cubemap::model_name(camera))},
          {"fov_degrees", cubemap::fov_degrees(camera)},
          {"project", project},
          {"unproject", unproject}};
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: reference_values REQUEST.json\n";
    return 2;
  }
  std::ifstream in(argv[1]);
  const json request = json::parse(in);
  json answer;
  for (const json& path : request["cameras"])
    answer["cameras"].push_back(camera_answers(cubemap::read_camera_model(path), request));

  std::vector<cubemap::BearingCorrespondence> correspondences;
  for (size_t i = 0; i < request["bearings1"].size(); ++i) {
    correspondences.push_back(
        {cubemap::measure_on_cube(vector3(request["bearings1"][i]).normalized()),
         cubemap::measure_on_cube(vector3(request["bearings2"][i]).normalized())});
  }
  Eigen::Matrix3d rotation;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) rotation(r, c) = request["rotation"][r][c];
  const cubemap::EpipolarModel model = cubemap::epipolar_model_from_pose(
      cubemap::Rigid3d(Eigen::Quaterniond(rotation), vector3(request["translation"])));
  const cubemap::FaceViews faces =
      cubemap::cube_face_views(cubemap::CubeGeometry(request["face_size"].get<int>()));
  for (const json& name : request["metrics"]) {
    const auto metric =
        cubemap::make_inlier_metric(*cubemap::metric_from_name(name.get<std::string>()), faces);
    json errors = json::array();
    for (const auto& c : correspondences) {
      const cubemap::EpipolarErrors e = metric->errors(model, c);
      errors.push_back({e.view1, e.view2, metric->is_inlier(model, c)});
    }
    cubemap::EssentialRansacOptions options;
    options.ransac.seed = request["seed"];
    const cubemap::EssentialResult result =
        cubemap::estimate_essential(correspondences, *metric, options);
    json inliers = json::array();
    for (char flag : result.inliers) inliers.push_back(flag != 0);
    const Eigen::Matrix3d r = result.model.cam2_from_cam1.rotation.toRotationMatrix();
    const Eigen::Vector3d& t = result.model.cam2_from_cam1.translation;
    answer["metrics"][name.get<std::string>()] = {
        {"errors", errors},
        {"success", result.success},
        {"inliers", inliers},
        {"iterations", result.stats.iterations},
        {"rotation",
         {{r(0, 0), r(0, 1), r(0, 2)}, {r(1, 0), r(1, 1), r(1, 2)}, {r(2, 0), r(2, 1), r(2, 2)}}},
        {"translation", {t.x(), t.y(), t.z()}}};
  }
  std::cout << answer.dump() << "\n";
  return 0;
}
