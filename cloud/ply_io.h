#pragma once
// PLY output of point clouds: binary little-endian, readable by Open3D, CloudCompare and MeshLab.
// Vertex properties: float x, y, z (mm, world frame); int frame; uchar camera; int column;
// float row; float intensity; float nx, ny, nz (the view direction, CloudPoint::view_W). Only
// types Open3D's tensor reader keeps (it drops uint, ushort, short and char: issue #12 s.4).

#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "cloud/point_cloud.h"

namespace povscan::cloud {

/// Writes `cloud` as binary little-endian PLY. Throws Error if the file cannot be written.
void WritePly(const PointCloud& cloud, const std::filesystem::path& file);

/// Writes a PLY as its points arrive, holding none of them: the vertices go to a temporary body
/// file, and Close() writes the header (whose count is known only then) and the body under the
/// final name. The file is byte-identical to WritePly of the same points in the same order.
class PlyWriter {
 public:
  /// Starts `file` (nothing appears under that name before Close()). `rejected`: a PLY of rejected
  /// points, each record followed by `uchar reason` (image_proc::RejectReason) and `float error`
  /// (mm against the truth, NaN without it), written with AppendRejected.
  explicit PlyWriter(std::filesystem::path file, bool rejected = false);
  /// Removes the temporary body if Close() was never reached.
  ~PlyWriter();
  PlyWriter(const PlyWriter&) = delete;
  PlyWriter& operator=(const PlyWriter&) = delete;
  /// Appends points. Throws Error naming the file if the disk refuses them.
  void Append(const PointCloud& points);
  /// Appends rejected points with their reasons and errors (a `rejected` writer only).
  void AppendRejected(const PointCloud& points,
                      const std::vector<uint8_t>& reasons,
                      const std::vector<float>& errors);
  /// Points appended so far.
  size_t size() const { return count_; }
  /// Writes the finished file. Throws Error naming the file if it cannot.
  void Close();

 private:
  std::filesystem::path file_, body_;
  std::FILE* out_{nullptr};
  size_t count_{0};
  bool rejected_{false};
};

/// Reads a PLY written by WritePly (ascii or binary_little_endian with those properties, or the
/// layout povscan wrote before: uint frame, ushort column, no nx/ny/nz, read with a zero view).
/// Throws Error for anything else: another element or property, a count the file cannot hold,
/// trailing bytes, a value out of its property's range, a non-finite value.
PointCloud ReadPly(const std::filesystem::path& file);

/// Every stride-th point of a PLY (as ReadPly checks it), stride the least that keeps at most
/// `max_points`, read in pieces so that memory stays flat for any cloud size. Sets the file's
/// vertex count and the stride when given.
PointCloud ReadPlyEvery(const std::filesystem::path& file,
                        size_t max_points,
                        size_t* total,
                        size_t* stride);

/// As ReadPly, from the file's bytes; `name` stands for the file in messages.
PointCloud ParsePly(const std::string& data, const std::string& name);

}  // namespace povscan::cloud
