#pragma once
// Transform T of Borangiu, Dogar & Dumitrache (IFAC 2008), section 3, equations (1)-(4), and the
// two uses the paper makes of it in the laser plane.
//
// Coordinates are the paper's: a 2D plane with x across and y up. For a circle centre
// O = (x0, y0), a point P = (px, py) maps to P' = (x0 + alpha, y0 - rho) with
//   alpha = atan((px - x0) / (y0 - py))   (eqs 1, 3; computed with atan2 so that it is continuous
//                                          below O and defined beside it),
//   rho   = |P - O|                       (eqs 2, 4).
// A circle of radius R about O maps to the horizontal line y' = y0 - R; a ray from O maps to the
// vertical line x' = x0 + alpha. T is undefined at O itself.
//
// Uses:
// - centred at the trapezoid's apex O', the trapezoid's sides are rays from O' and become
//   vertical lines, so the scanned profile meets them where its image crosses x' = x0 +- alpha_s;
//   the y' there gives the distance from O' (SideCrossings);
// - centred at a laser origin (or a camera centre), a profile point is hidden exactly when another
//   part of the profile's image lies above it at the same x' (closer to the centre): vertical
//   walls that occlude show up as folds, concavities of the image (VisibleFrom).

#include <Eigen/Core>
#include <vector>

namespace povscan::planner {

/// A point of the plane in the paper's coordinates: x across, y up, mm.
using Point2 = Eigen::Vector2d;

/// P' = T_O(P). Throws Error if P coincides with O.
Point2 TransformT(const Point2& O, const Point2& P);

/// The inverse: the point P with T_O(P) = P'.
Point2 InverseTransformT(const Point2& O, const Point2& P_prime);

/// For each vertex of `profile` (a polyline, in order), whether the segment from `centre` to it is
/// free of the rest of the profile, decided in T's image centred at `centre`: hidden where a
/// segment of the image lies above the vertex at the same alpha (within `tol_mm` in rho).
std::vector<bool> VisibleFrom(const Point2& centre,
                              const std::vector<Point2>& profile,
                              double tol_mm = 1e-6);

/// Where `profile` crosses the ray from `apex` at angle `alpha` (radians from straight down,
/// positive towards +x): read off T's image centred at the apex, nearest crossing first.
std::vector<Point2> SideCrossings(const Point2& apex,
                                  double alpha,
                                  const std::vector<Point2>& profile);

}  // namespace povscan::planner
