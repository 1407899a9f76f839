#include "machining/height_grid.h"

#include <algorithm>
#include <atomic>
#include <exception>
#include <mutex>
#include <thread>

#include "core/error.h"

namespace povscan::machining {

HeightGrid HeightGrid::Make(const Eigen::Vector2d& origin,
                            double cell,
                            int nx,
                            int ny,
                            float fill,
                            const std::string& source) {
  POVSCAN_THROW_UNLESS(cell > 0 && std::isfinite(cell), source, "cell must be > 0, got ", cell);
  POVSCAN_THROW_UNLESS(nx > 0 && ny > 0, source, "a grid needs cells, got ", nx, " x ", ny);
  const int64_t n = static_cast<int64_t>(nx) * ny;
  POVSCAN_THROW_UNLESS(n <= kMaxGridCells,
                       source,
                       nx,
                       " x ",
                       ny,
                       " = ",
                       n,
                       " cells of ",
                       cell,
                       " mm is more than the limit of ",
                       kMaxGridCells,
                       "; use larger cells or a smaller region");
  HeightGrid g;
  g.origin = origin;
  g.cell = cell;
  g.nx = nx;
  g.ny = ny;
  g.z.assign(static_cast<size_t>(n), fill);
  return g;
}

int64_t CheckedCellCount(const Eigen::AlignedBox2d& region,
                         double cell,
                         const std::string& source) {
  POVSCAN_THROW_UNLESS(cell > 0 && std::isfinite(cell), source, "cell must be > 0, got ", cell);
  const Eigen::Vector2d size = region.sizes();
  POVSCAN_THROW_UNLESS(
      size.x() > 0 && size.y() > 0, source, "the region is empty: ", size.x(), " x ", size.y());
  const double nx = std::ceil(size.x() / cell - 1e-9), ny = std::ceil(size.y() / cell - 1e-9);
  POVSCAN_THROW_UNLESS(nx * ny <= static_cast<double>(kMaxGridCells),
                       source,
                       size.x(),
                       " x ",
                       size.y(),
                       " mm at ",
                       cell,
                       " mm cells is ",
                       nx * ny,
                       " cells, more than the limit of ",
                       kMaxGridCells,
                       "; use larger cells or a smaller region");
  return static_cast<int64_t>(nx * ny);
}

HeightGrid HeightGrid::Over(const Eigen::AlignedBox2d& region,
                            double cell,
                            float fill,
                            const std::string& source) {
  CheckedCellCount(region, cell, source);
  const Eigen::Vector2d size = region.sizes();
  return Make(region.min(),
              cell,
              static_cast<int>(std::ceil(size.x() / cell - 1e-9)),
              static_cast<int>(std::ceil(size.y() / cell - 1e-9)),
              fill,
              source);
}

float HeightGrid::Clamped(int i, int j) const {
  return At(std::clamp(i, 0, nx - 1), std::clamp(j, 0, ny - 1));
}

void ParallelRows(int rows, int threads, const std::function<void(int)>& body) {
  if (threads <= 0) threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  threads = std::max(1, std::min(threads, rows));
  std::atomic<int> next{0};
  std::exception_ptr error;
  std::mutex mutex;
  auto worker = [&] {
    try {
      for (int j = next++; j < rows; j = next++) body(j);
    } catch (...) {
      std::lock_guard<std::mutex> lock(mutex);
      if (!error) error = std::current_exception();
      next = rows;
    }
  };
  if (threads == 1) {
    worker();
  } else {
    std::vector<std::thread> pool;
    for (int t = 0; t < threads; ++t) pool.emplace_back(worker);
    for (auto& t : pool) t.join();
  }
  if (error) std::rethrow_exception(error);
}

}  // namespace povscan::machining
