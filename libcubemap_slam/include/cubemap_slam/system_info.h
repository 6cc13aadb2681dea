#pragma once

#include <string>

namespace cubemap_slam {

/// A one-line description of the SLAM library and the libcubemap it was built with.
std::string system_info();

}  // namespace cubemap_slam
