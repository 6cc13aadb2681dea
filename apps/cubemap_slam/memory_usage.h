#pragma once

namespace cubemap_cli {

/// The process' resident memory now (VmRSS) and at its peak so far (VmHWM), in MB, from
/// /proc/self/status; 0 where it cannot be read.
double resident_mb();
double peak_resident_mb();

}  // namespace cubemap_cli
