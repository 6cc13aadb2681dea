#pragma once

#include <istream>
#include <string>

#include "cubemap/ocam_model.h"

namespace cubemap {

/// Parses OCamCalib's calib_results.txt. The toolbox stores the centre as (row, column),
/// applies the affine matrix [c d; e 1] to (row, column) offsets, and its polynomial gives a z
/// that is negative for a forward ray; the result is converted to OcamParams' frame (x right =
/// column, y down = row, z forward):
///   center = (column, row), affine = [1 e; d c], unproject_poly = -pol,
///   project_poly[i] = (-1)^i invpol[i]  (the toolbox's angle is -alpha).
/// A file without inverse coefficients ("0" count) gets a fitted one from OcamModel. The
/// toolbox's format has no field of view; an optional comment line
/// "#field of view (degrees): 190" (written by write_ocam_calib_txt) sets it.
/// Throws FileFormatError "<name>:<line>: <problem>".
OcamParams parse_ocam_calib_txt(std::istream& in, const std::string& name);

/// Parses the flat YAML camera of CubemapSLAM / MultiCol-SLAM: Camera.Iw, Camera.Ih,
/// Camera.a0.. (pol), Camera.pol0.. (invpol), Camera.u0 (column), Camera.v0 (row), Camera.c/d/e
/// applied to (column, row) offsets, optional Camera.fov (degrees, full angle).
/// Throws FileFormatError naming the key and its line.
OcamParams parse_cubemapslam_yaml(const std::string& text, const std::string& name);

/// Reads a camera file: ".yaml"/".yml" as parse_cubemapslam_yaml, anything else as
/// calib_results.txt. `fov_degrees` > 0 overrides the file's field of view. Throws
/// FileFormatError (also for parameters that OcamModel rejects).
OcamModel read_ocam_model(const std::string& path, double fov_degrees = 0.0);

/// Writes `model` as calib_results.txt (the inverse conversion of parse_ocam_calib_txt), with
/// its field of view as the comment line above. Needs an affine matrix of the toolbox's form
/// [1 e; d c] (true of every model read from calib_results.txt).
void write_ocam_calib_txt(const OcamModel& model, std::ostream& out);

}  // namespace cubemap
