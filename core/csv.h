#pragma once
// Reading povscan's own CSV files (frames, latched locations) with file:line in every error.

#include <filesystem>
#include <string>
#include <vector>

namespace povscan {

/// One data row of a CSV file.
struct CsvRow {
  std::vector<std::string> cells;
  std::string where;  ///< "file:line", for messages.
  /// Cell i as a number; throws Error naming the file, line and cell.
  double Number(size_t i) const;
};

/// Reads `file`, whose header must start with `header_prefix`; every non-empty data row must have
/// exactly `columns` cells. Throws Error otherwise.
std::vector<CsvRow> ReadCsv(const std::filesystem::path& file,
                            const std::string& header_prefix,
                            size_t columns);

}  // namespace povscan
