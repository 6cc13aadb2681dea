#pragma once

#include <string>
#include <utility>
#include <vector>

namespace cubemap_cli {

/// The JavaScript libraries the HTML report inlines, as (path they were read from, text):
/// Chart.js, three.js and three's OrbitControls, from Debian's libjs-chart.js and libjs-three
/// at build time. Empty when the build did not find them.
std::vector<std::pair<std::string, std::string>> report_scripts();

}  // namespace cubemap_cli
