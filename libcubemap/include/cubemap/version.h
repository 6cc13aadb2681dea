#pragma once

namespace cubemap {

/// The library's version, "major.minor.patch".
const char* version();

}  // namespace cubemap
