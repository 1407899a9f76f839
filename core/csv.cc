#include "core/csv.h"

#include <fstream>
#include <sstream>

#include "core/error.h"

namespace povscan {

double CsvRow::Number(size_t i) const {
  double v = 0;
  POVSCAN_THROW_UNLESS(
      ParseNumber(cells.at(i), &v), where, "cell ", i + 1, " is not a number: '", cells.at(i), "'");
  return v;
}

std::vector<CsvRow> ReadCsv(const std::filesystem::path& file,
                            const std::string& header_prefix,
                            size_t columns) {
  std::ifstream in(file);
  POVSCAN_THROW_UNLESS(in.good(), file.string(), "cannot read file");
  std::string line;
  std::getline(in, line);
  POVSCAN_THROW_UNLESS(line.rfind(header_prefix, 0) == 0,
                       Str(file.string(), ":1"),
                       "unexpected header '",
                       line,
                       "'; expected one starting '",
                       header_prefix,
                       "'");
  std::vector<CsvRow> rows;
  for (int line_no = 2; std::getline(in, line); ++line_no) {
    if (line.empty()) continue;
    CsvRow r;
    r.where = Str(file.string(), ":", line_no);
    std::istringstream ls(line);
    for (std::string cell; std::getline(ls, cell, ',');) r.cells.push_back(cell);
    POVSCAN_THROW_UNLESS(
        r.cells.size() == columns, r.where, "expected ", columns, " columns, got ", r.cells.size());
    rows.push_back(std::move(r));
  }
  return rows;
}

}  // namespace povscan
