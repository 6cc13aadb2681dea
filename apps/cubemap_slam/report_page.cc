#include "report_page.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

#include "cubemap_slam/eval/trajectory_evaluation.h"
#include "cubemap_slam/io/atomic_file.h"
#include "cubemap_slam/io/tum_trajectory.h"
#include "report_scripts.h"

namespace cubemap_cli {
using namespace cubemap_slam;
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// Most points drawn in the 3D view and poses per trajectory: a long run's page stays small.
constexpr size_t kMaxPoints = 40000;
constexpr size_t kMaxPoses = 6000;

// The page's fixed layout (CSS pixels): a header, then 2 columns of panels and a wide one.
constexpr int kMargin = 16, kHeader = 200, kPanelWidth = 652, kPanelHeight = 380, kTitle = 28;
struct Panel {
  const char* id;
  const char* title;
  int column, row;
  bool wide;
};
constexpr Panel kPanels[] = {
    {"top", "Trajectory, top view (x, y)", 0, 0, false},
    {"side", "Trajectory, side view (x, z)", 1, 0, false},
    {"error", "Position error along the path", 0, 1, false},
    {"points", "Tracked map points per frame", 1, 1, false},
    {"time", "Time per frame by stage (ms)", 0, 2, false},
    {"mapping", "Local mapping time per keyframe (ms)", 1, 2, false},
    {"map3d", "Map points, keyframes and trajectory (drag to turn, wheel to zoom)", 0, 3, true},
};

struct Box {
  int x, y, width, height;
};
Box panel_box(const Panel& p) {
  const int width = p.wide ? 2 * kPanelWidth + kMargin : kPanelWidth;
  return {kMargin + p.column * (kPanelWidth + kMargin),
          kMargin + kHeader + p.row * (kPanelHeight + kMargin), width, kPanelHeight};
}

std::string read_text(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path.string() + ": cannot open the file");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

double rounded(double v, double unit) { return std::round(v / unit) * unit; }

json position(const Eigen::Vector3d& p) {
  return json::array({rounded(p.x(), 1e-4), rounded(p.y(), 1e-4), rounded(p.z(), 1e-4)});
}

/// Every k-th element so that at most `limit` remain.
size_t stride_for(size_t count, size_t limit) {
  return count <= limit ? 1 : (count + limit - 1) / limit;
}

struct PlyPoints {
  std::vector<Eigen::Vector3d> positions;
  std::vector<std::array<int, 3>> colours;
};

/// The points of our map.ply (ASCII: x y z red green blue face observations).
PlyPoints read_map_ply(const fs::path& path) {
  PlyPoints out;
  std::istringstream in(read_text(path));
  std::string line;
  bool header = true;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (header) {
      if (number == 1 && line != "ply")
        throw std::runtime_error(path.string() + ":1: not a PLY file");
      if (line == "end_header") header = false;
      continue;
    }
    std::istringstream fields(line);
    Eigen::Vector3d p;
    std::array<int, 3> c{};
    if (!(fields >> p.x() >> p.y() >> p.z() >> c[0] >> c[1] >> c[2]))
      throw std::runtime_error(path.string() + ":" + std::to_string(number) +
                               ": expected x y z red green blue");
    out.positions.push_back(p);
    out.colours.push_back(c);
  }
  return out;
}

json summary_rows(const json& stats, const std::optional<TrajectoryEvaluation>& ev) {
  const json totals = stats.value("totals", json::object());
  json rows = json::array();
  auto add = [&](const std::string& name, const std::string& value) {
    rows.push_back(json::array({name, value}));
  };
  auto number = [](double v, int decimals) {
    std::ostringstream s;
    s.setf(std::ios::fixed);
    s.precision(decimals);
    s << v;
    return s.str();
  };
  const double frames = totals.value("frames", 0.0);
  add("frames", number(frames, 0));
  add("tracked", number(totals.value("tracked_frames", 0.0), 0) + " (" +
                     number(totals.value("tracked_percent", 0.0), 1) + " %)");
  add("keyframes", number(totals.value("keyframes", 0.0), 0) + " in the map, " +
                       number(totals.value("keyframes_inserted", 0.0), 0) + " made");
  add("map points", number(totals.value("map_points", 0.0), 0));
  const json loops = stats.value("loop_closing", json::object());
  add("loops closed", loops.value("enabled", false)
                          ? number(loops.value("accepted", 0.0), 0) + " of " +
                                number(loops.value("detected", 0.0), 0) + " detected"
                          : "loop closing off");
  if (const json atlas = stats.value("atlas", json::object()); !atlas.empty()) {
    add("maps", number(atlas.value("maps_started", 1.0), 0) + " started, " +
                    number(atlas.value("maps_merged", 0.0), 0) + " merged, " +
                    number(atlas.value("maps_left", 1.0), 0) +
                    " left (the trajectory is the main map's)");
  }
  if (const json scale = stats.value("scale", json::object()); !scale.empty())
    add("scale", scale.value("fixed_by_rig", false) ? "metric, fixed by the rig"
                 : scale.value("cameras", 1.0) > 1.0
                     ? "not fixed: the map started monocular, with too few stereo depths to "
                       "scale it; evaluated after a Sim(3) alignment"
                     : "not fixed (one camera): evaluated after a Sim(3) alignment");
  const json events = stats.value("tracking_events", json::object());
  add("lost / relocalized",
      number(events.value("lost", 0.0), 0) + " / " + number(events.value("relocalized", 0.0), 0));
  add("ATE RMSE", ev ? number(ev->ate_rmse, 4) + " m (" + number(ev->ate_rmse_percent_of_path, 3) +
                           " % of " + number(ev->path_length, 2) + " m, Sim(3) aligned)"
                     : "no ground truth");
  add("time per frame", number(totals.value("median_frame_ms", 0.0), 1) +
                            " ms median (all stages), " +
                            number(totals.value("median_wall_ms", 0.0), 1) + " ms wall");
  add("peak memory", number(totals.value("peak_rss_mb", 0.0), 0) + " MB");
  return rows;
}

json run_data(const fs::path& folder, const std::string& groundtruth_file) {
  const fs::path stats_path = folder / "stats.json";
  json stats;
  try {
    stats = json::parse(read_text(stats_path));
  } catch (const json::exception& e) {
    throw std::runtime_error(stats_path.string() + ": not valid JSON (" + e.what() + ")");
  }
  const Trajectory estimate = read_tum_trajectory((folder / "trajectory.txt").string());
  const Trajectory keyframes = read_tum_trajectory((folder / "keyframes.txt").string());
  const PlyPoints points = read_map_ply(folder / "map.ply");
  std::optional<Trajectory> groundtruth;
  const fs::path gt_path =
      groundtruth_file.empty() ? folder / "groundtruth.txt" : fs::path(groundtruth_file);
  if (!groundtruth_file.empty() || fs::exists(gt_path))
    groundtruth = read_tum_trajectory(gt_path.string());

  std::optional<TrajectoryEvaluation> ev;
  Sim3 to_world;  // the map's frame into the ground truth's
  if (groundtruth && estimate.size() >= 3) {
    try {
      ev = evaluate_trajectory(estimate, *groundtruth);
      to_world = ev->alignment;
    } catch (const std::invalid_argument&) {
      // No poses in common: drawn in the map's own frame.
    }
  }
  json data;
  data["title"] = fs::weakly_canonical(folder).filename().string();
  data["summary"] = summary_rows(stats, ev);
  // The ground truth's world is z-up; the map's own frame is the first camera's (y down).
  data["up"] = ev ? json::array({0, 0, 1}) : json::array({0, -1, 0});
  auto trajectory_json = [&](const Trajectory& t, bool align) {
    json out = json::array();
    const size_t step = stride_for(t.size(), kMaxPoses);
    for (size_t i = 0; i < t.size(); i += step)
      out.push_back(position(align ? to_world * t[i].world_from_cam.translation
                                   : t[i].world_from_cam.translation));
    return out;
  };
  data["estimate"] = trajectory_json(estimate, true);
  data["keyframes"] = trajectory_json(keyframes, true);
  data["groundtruth"] = ev ? trajectory_json(*groundtruth, false) : json::array();
  json errors = json::array();
  if (ev) {
    double along = 0.0;
    const size_t step = stride_for(ev->matches.size(), kMaxPoses);
    for (size_t k = 0; k < ev->matches.size(); ++k) {
      if (k > 0) {
        along += ((*groundtruth)[ev->matches[k].second].world_from_cam.translation -
                  (*groundtruth)[ev->matches[k - 1].second].world_from_cam.translation)
                     .norm();
      }
      if (k % step == 0)
        errors.push_back(json::array({rounded(along, 1e-3), rounded(100.0 * ev->errors[k], 1e-3)}));
    }
  }
  data["errors_cm"] = errors;
  json frames = json::array();
  for (const json& f : stats.value("per_frame", json::array())) {
    frames.push_back(json::array(
        {f.value("index", 0), f.value("tracked_points", 0),
         rounded(f.value("decode_ms", 0.0), 1e-3), rounded(f.value("remap_ms", 0.0), 1e-3),
         rounded(f.value("features_ms", 0.0), 1e-3), rounded(f.value("tracking_ms", 0.0), 1e-3),
         f.value("state", std::string())}));
  }
  data["frames"] = frames;
  data["mapping_ms"] = stats.value("mapping_keyframe_ms", json::array());
  json xyz = json::array(), rgb = json::array();
  const size_t step = stride_for(points.positions.size(), kMaxPoints);
  for (size_t i = 0; i < points.positions.size(); i += step) {
    const Eigen::Vector3d p = to_world * points.positions[i];
    for (int a = 0; a < 3; ++a) {
      xyz.push_back(rounded(p[a], 1e-4));
      rgb.push_back(points.colours[i][a]);
    }
  }
  data["points"] = xyz;
  data["colours"] = rgb;
  data["points_total"] = points.positions.size();
  return data;
}

// The page's script: charts from DATA, the 3D view, and the status on <body>.
constexpr const char* kPageScript = R"js(
(function () {
  const body = document.body;
  window.addEventListener('error', e => { body.dataset.status = 'error: ' + e.message; });
  const consoleError = console.error;
  console.error = function (...args) {
    body.dataset.status = 'error: ' + args.join(' ');
    consoleError.apply(console, args);
  };
  const table = document.getElementById('summary');
  for (const [name, value] of DATA.summary) {
    const row = table.insertRow();
    row.insertCell().textContent = name;
    row.insertCell().textContent = value;
  }
  document.getElementById('title').textContent = 'cubemap_slam run: ' + DATA.title;
  Chart.defaults.animation = false;
  Chart.defaults.maintainAspectRatio = false;
  Chart.defaults.font.size = 11;
  const blue = '#1f77b4', grey = '#888888', red = '#d62728', green = '#2ca02c', orange = '#ff7f0e',
        purple = '#9467bd';
  const points = (list, i, j) => list.map(p => ({x: p[i], y: p[j]}));
  const axes = (x, y, extra) => Object.assign({
    x: {type: 'linear', title: {display: true, text: x}},
    y: {type: 'linear', title: {display: true, text: y}}}, extra || {});
  const line = (label, data, colour, more) => Object.assign(
      {label, data, borderColor: colour, backgroundColor: colour, showLine: true, pointRadius: 0,
       borderWidth: 2}, more || {});
  const chart = (id, type, datasets, scales, more) => new Chart(
      document.getElementById('c-' + id), Object.assign({type, data: {datasets}, options: {scales,
      plugins: {legend: {position: 'bottom', labels: {boxWidth: 12}}}}}, more || {}));
  const note = (id, text) => {
    const panel = document.querySelector('#p-' + id + ' .chart');
    panel.innerHTML = '<p class="note">' + text + '</p>';
  };
  for (const [id, j, name] of [['top', 1, 'y (m)'], ['side', 2, 'z (m)']]) {
    const sets = [];
    if (DATA.groundtruth.length) sets.push(line('ground truth', points(DATA.groundtruth, 0, j), grey));
    sets.push(line('estimate', points(DATA.estimate, 0, j), blue));
    sets.push(line('keyframes', points(DATA.keyframes, 0, j), red,
                   {showLine: false, pointRadius: 2}));
    chart(id, 'scatter', sets, axes('x (m)', name));
  }
  if (DATA.errors_cm.length) {
    chart('error', 'scatter', [line('error', DATA.errors_cm.map(e => ({x: e[0], y: e[1]})), red,
                                    {fill: 'origin', backgroundColor: 'rgba(214,39,40,0.25)'})],
          axes('distance along the ground truth (m)', 'error (cm)'));
  } else {
    note('error', 'No ground truth in this run folder (give report --gt FILE).');
  }
  chart('points', 'scatter', [line('tracked points', DATA.frames.map(f => ({x: f[0], y: f[1]})), green)],
        axes('frame', 'points'));
  const stages = [['decode', 2, grey], ['remap', 3, orange], ['features', 4, blue],
                  ['tracking', 5, purple]];
  chart('time', 'scatter', stages.map(([name, k, colour], i) => line(
            name, DATA.frames.map(f => ({x: f[0], y: f[k]})), colour,
            {fill: i ? '-1' : 'origin', backgroundColor: colour + '88'})),
        axes('frame', 'ms', {y: {type: 'linear', stacked: true, title: {display: true, text: 'ms'}}}));
  if (DATA.mapping_ms.length) {
    new Chart(document.getElementById('c-mapping'), {type: 'bar',
      data: {labels: DATA.mapping_ms.map((_, i) => i),
             datasets: [{label: 'keyframe', data: DATA.mapping_ms, backgroundColor: orange}]},
      options: {scales: {x: {title: {display: true, text: 'keyframe (in mapping order)'}},
                         y: {title: {display: true, text: 'ms'}}},
                plugins: {legend: {display: false}}}});
  } else {
    note('mapping', 'No keyframe was mapped in this run (localization, or mapping off).');
  }
  // The map in 3D.
  const canvas = document.getElementById('c-map3d');
  const renderer = new THREE.WebGLRenderer({canvas, antialias: true, preserveDrawingBuffer: true});
  renderer.setPixelRatio(1);
  renderer.setSize(canvas.clientWidth, canvas.clientHeight, false);
  const scene = new THREE.Scene();
  scene.background = new THREE.Color(0x12161c);
  const cloud = new THREE.BufferGeometry();
  cloud.setAttribute('position', new THREE.Float32BufferAttribute(DATA.points, 3));
  cloud.setAttribute('color', new THREE.Float32BufferAttribute(DATA.colours.map(c => c / 255), 3));
  scene.add(new THREE.Points(cloud, new THREE.PointsMaterial(
      {size: 2, sizeAttenuation: false, vertexColors: true})));
  const polyline = (list, colour) => {
    const g = new THREE.BufferGeometry();
    g.setAttribute('position', new THREE.Float32BufferAttribute(list.flat(), 3));
    scene.add(new THREE.Line(g, new THREE.LineBasicMaterial({color: colour})));
    return g;
  };
  if (DATA.groundtruth.length) polyline(DATA.groundtruth, 0x999999);
  polyline(DATA.estimate, 0x4aa3ff);
  const kfs = new THREE.BufferGeometry();
  kfs.setAttribute('position', new THREE.Float32BufferAttribute(DATA.keyframes.flat(), 3));
  scene.add(new THREE.Points(kfs, new THREE.PointsMaterial(
      {size: 6, sizeAttenuation: false, color: 0xff4040})));
  const box = new THREE.Box3().setFromBufferAttribute(kfs.getAttribute('position'));
  const centre = box.getCenter(new THREE.Vector3());
  const size = Math.max(box.getSize(new THREE.Vector3()).length(), 1e-3);
  const camera = new THREE.PerspectiveCamera(50, canvas.clientWidth / canvas.clientHeight,
                                             size / 1000, size * 100);
  camera.up.set(DATA.up[0], DATA.up[1], DATA.up[2]);
  const up = new THREE.Vector3(DATA.up[0], DATA.up[1], DATA.up[2]);
  const side = new THREE.Vector3(1, 0, 0).cross(up).normalize();
  camera.position.copy(centre).addScaledVector(up, 0.9 * size).addScaledVector(side, -1.1 * size);
  const controls = new THREE.OrbitControls(camera, canvas);
  controls.target.copy(centre);
  controls.update();
  const draw = () => renderer.render(scene, camera);
  controls.addEventListener('change', draw);
  draw();
  if (!body.dataset.status) body.dataset.status = 'drawn';
})();
)js";

std::string script_tag(const std::string& code) { return "<script>\n" + code + "\n</script>\n"; }

}  // namespace

std::string report_panel_layout() {
  std::ostringstream s;
  for (const Panel& p : kPanels) {
    const Box b = panel_box(p);
    s << p.id << " " << b.x << " " << b.y + kTitle << " " << b.width << " " << b.height - kTitle
      << "\n";
  }
  return s.str();
}

std::string run_report_html(const std::string& run_folder, const std::string& groundtruth) {
  const auto scripts = report_scripts();
  if (scripts.size() != 3)
    throw std::runtime_error(
        "report: this build has no Chart.js / three.js (install libjs-chart.js and libjs-three, "
        "then build again)");
  const json data = run_data(run_folder, groundtruth);
  std::ostringstream html;
  html << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n<title>cubemap_slam "
          "report</title>\n<style>\n"
       << "body{font-family:sans-serif;margin:0;background:#fff;color:#222;width:"
       << 2 * kPanelWidth + 3 * kMargin
       << "px;height:" << kMargin + kHeader + 4 * (kPanelHeight + kMargin)
       << "px;position:relative}\n"
       << "#head{position:absolute;left:" << kMargin << "px;top:" << kMargin
       << "px;height:" << kHeader << "px;overflow:hidden}\n"
       << "h1{font-size:18px;margin:0 0 6px 0}\n#summary td{padding:0 14px 0 0;font-size:13px}\n"
       << ".panel{position:absolute;border:1px solid #ccc;box-sizing:border-box}\n"
       << ".panel h2{font-size:13px;margin:0;padding:6px 8px;height:" << kTitle
       << "px;box-sizing:border-box}\n.chart{position:absolute;left:0;right:0;bottom:0;top:"
       << kTitle << "px}\n.chart canvas{width:100%;height:100%;display:block}\n"
       << ".note{margin:24px;color:#666}\n</style></head>\n<body>\n"
       << "<div id=\"head\"><h1 id=\"title\"></h1><table id=\"summary\"></table></div>\n";
  for (const Panel& p : kPanels) {
    const Box b = panel_box(p);
    html << "<div class=\"panel\" id=\"p-" << p.id << "\" style=\"left:" << b.x << "px;top:" << b.y
         << "px;width:" << b.width << "px;height:" << b.height << "px\"><h2>" << p.title
         << "</h2><div class=\"chart\"><canvas id=\"c-" << p.id << "\"></canvas></div></div>\n";
  }
  for (const auto& [path, code] : scripts) html << "<!-- " << path << " -->\n" << script_tag(code);
  // The data as a JSON literal; "</" cannot end the script early.
  std::string literal = data.dump();
  for (size_t at = 0; (at = literal.find("</", at)) != std::string::npos; at += 3)
    literal.replace(at, 2, "<\\/");
  html << script_tag("const DATA = " + literal + ";") << script_tag(kPageScript)
       << "</body></html>\n";
  return html.str();
}

void write_run_report(const std::string& run_folder, const std::string& out,
                      const std::string& groundtruth) {
  const std::string target = out.empty() ? (fs::path(run_folder) / "report.html").string() : out;
  write_file_atomically(target, run_report_html(run_folder, groundtruth));
}

}  // namespace cubemap_cli
