#include "cubemap/version.h"

namespace cubemap {

const char* version() { return CUBEMAP_VERSION_STRING; }

}  // namespace cubemap
