#pragma once
// The expected error of a reconstructed point from the geometry of the view that measured it, for
// choosing the best of several views of one spot (issue #18 s.3). It ranks views; its unit is mm
// per unit of subpixel noise on a stripe of peak 1 at normal incidence.
//
//   e = |dp/dv| / (A cos theta_L)
//
// - |dp/dv|: how far the triangulated point moves along the laser plane for one sensor row of
//   stripe error, at the point's own pixel (exact, by triangulating rows v +- 0.5). To first order
//   it is z^2 / (b f) for range z, baseline b and focal length f in pixels (Blais, "Review of 20
//   years of range sensor development", J. Electronic Imaging 13(1), 2004, eq. 2): the paper's
//   probe has 0.10 mm/px at 71 mm and 0.72 mm/px at 242 mm (`povscan probe-info`).
// - 1 / A: the subpixel centre of a peak of amplitude A under additive image noise is uncertain
//   in proportion to noise / A (the extractor's signal-to-noise; A is the stripe's peak value).
// - 1 / cos theta_L: the sheet's footprint across the stripe widens as 1 / cos of the laser's
//   incidence on the surface, and the peak's centre error with it; tilted surfaces and edges are
//   where peak-finding triangulation errs most (Curless & Levoy, "Better optical triangulation
//   through spacetime analysis", ICCV 1995, section 2).

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "cloud/point_cloud.h"
#include "core/probe.h"

namespace povscan::cloud {

/// |dp/dv|: mm along the laser plane per sensor row at camera `cam`'s pixel (u, v); infinity
/// where the rows around v do not triangulate.
double MillimetresPerRow(const Probe& probe, int cam, double u, double v);

/// The expected error e of point `q` (its camera, column, row and peak) measured with the laser
/// from `laser_origin_W` on a surface of unit normal `normal_W` (either orientation).
double ExpectedPointError(const Probe& probe,
                          const CloudPoint& q,
                          const Eigen::Vector3d& laser_origin_W,
                          const Eigen::Vector3d& normal_W);

/// The sigma (px, along the sensor column) of the laser sheet's image at camera `cam`'s pixel
/// (u, v) on a surface square to the probe axis z_P; NaN where the rows about v do not triangulate.
/// On a locally planar surface of any normal, one row of stripe error moves the point along its
/// camera ray to the surface by E = sigma_s / (|n_s . r| sigma_v), sigma_s the sheet's thickness
/// sigma, n_s its normal, r the pixel's ray and sigma_v the stripe's sigma in rows: a stripe's
/// width measures how a stripe error costs (docs/robust.md derives it). Square to z_P, E_0 =
/// |dp/dv . z_P| / |r . z_P| (dp/dv as for MillimetresPerRow), so this returns sigma_s / (|n_s . r|
/// E_0), and a stripe of sigma sigma_v costs sigma_0 / sigma_v times as much as there.
double FaceOnStripeSigma(const Probe& probe, int cam, double u, double v);

/// FaceOnStripeSigma at every pixel of camera `cam` (CV_32FC1, the sensor's rows x columns).
cv::Mat FaceOnStripeSigmaImage(const Probe& probe, int cam);

}  // namespace povscan::cloud
