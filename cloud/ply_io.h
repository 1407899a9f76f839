#pragma once
// PLY output of point clouds: binary little-endian, readable by Open3D, CloudCompare and MeshLab.
// Vertex properties: float x, y, z (mm, world frame); uint frame; uchar camera; ushort column;
// float row; float intensity.

#include <filesystem>

#include "cloud/point_cloud.h"

namespace povscan::cloud {

/// Writes `cloud` as binary little-endian PLY. Throws Error if the file cannot be written.
void WritePly(const PointCloud& cloud, const std::filesystem::path& file);

/// Reads a PLY written by WritePly (ascii or binary_little_endian with those properties).
PointCloud ReadPly(const std::filesystem::path& file);

}  // namespace povscan::cloud
