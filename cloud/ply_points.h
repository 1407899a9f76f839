#pragma once
// The points of any PLY, for clouds that povscan did not write (`povscan score`, datasets): every
// format (ascii, binary little or big endian), any elements, properties and lists, x, y and z
// taken by name. povscan's own clouds are read, strictly and with all their attributes, by
// ReadPly (cloud/ply_io.h).

#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <vector>

namespace povscan::cloud {

/// The x, y, z of every vertex of the PLY in `data`; `name` stands for the file in messages.
/// Throws Error for anything it cannot read, a non-finite coordinate, a count the bytes cannot
/// hold, or no vertex at all.
std::vector<Eigen::Vector3d> ParsePlyPoints(const std::string& data, const std::string& name);

/// ParsePlyPoints of the file's bytes. Throws Error naming the file if it cannot be read.
std::vector<Eigen::Vector3d> ReadPlyPoints(const std::filesystem::path& file);

}  // namespace povscan::cloud
