#include "cubemap_slam/system_info.h"

#include "cubemap/version.h"

namespace cubemap_slam {

std::string system_info() {
  return std::string("cubemap_slam on libcubemap ") + cubemap::version();
}

}  // namespace cubemap_slam
