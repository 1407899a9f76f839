/* wcog: a windowed, thresholded centre of gravity as a povscan stripe-extractor plug-in
 * (docs/plugins.md). It copies povscan's built-in `cog` method (image_proc/stripe_extractor.cc)
 * step for step, so that `povscan validate` can show a plug-in agreeing with its built-in twin:
 *
 *  1. in each column, the first brightest row k of the band;
 *  2. the background: the scene's, or (background = -1) the median of 15 samples spread over the
 *     band;
 *  3. no stripe if the peak is less than min_peak above the background, lies on the band's edge,
 *     or a neighbour of the peak is below min_flank_ratio of it (a stripe cut by an edge);
 *  4. the centre of gravity of (I - T)+ over rows k - window_px .. k + window_px, with
 *     T = background + cog_threshold (peak - background) (e.g. Fisher & Naidu, "A comparison of
 *     algorithms for subpixel peak detection", 1996).
 *
 * Build: cc -shared -fPIC -O2 wcog.c -o wcog.so (with povscan_extractor_abi.h beside it). */
#include <math.h>

#include "povscan_extractor_abi.h"

/* Pixel (r, u) of the band. */
static float At(const povscan_image_band* b, int r, int u) {
  return b->pixels[(int64_t)(r - b->first_row) * b->row_stride + u];
}

/* The median of 15 samples spread evenly over the band in column u. */
static double AutoBackground(const povscan_image_band* b, int u) {
  float s[15];
  for (int i = 0; i < 15; ++i)
    s[i] = At(b, b->first_row + (b->last_row - b->first_row) * i / 14, u);
  for (int i = 1; i < 15; ++i) /* insertion sort: 15 values */
    for (int j = i; j > 0 && s[j - 1] > s[j]; --j) {
      const float t = s[j];
      s[j] = s[j - 1];
      s[j - 1] = t;
    }
  return s[7];
}

/* Column u: 1 and *row, *confidence if it has a stripe, else 0. */
static int Column(const povscan_image_band* b,
                  const povscan_extractor_params* p,
                  int u,
                  double* row,
                  double* confidence) {
  const int first = b->first_row, last = b->last_row;
  int k = first;
  for (int r = first + 1; r <= last; ++r)
    if (At(b, r, u) > At(b, k, u)) k = r;
  const double bg = p->background < 0 ? AutoBackground(b, u) : p->background;
  const double peak = At(b, k, u);
  if (peak - bg < p->min_peak || k == first || k == last) return 0;
  const double flank = p->min_flank_ratio * (peak - bg);
  if (At(b, k - 1, u) - bg < flank || At(b, k + 1, u) - bg < flank) return 0;
  const int lo = k - p->window_px < first ? first : k - p->window_px;
  const int hi = k + p->window_px > last ? last : k + p->window_px;
  const double t = bg + p->cog_threshold * (peak - bg);
  double sw = 0, swx = 0;
  for (int r = lo; r <= hi; ++r) {
    const double w = At(b, r, u) - t;
    if (w <= 0) continue;
    sw += w;
    swx += w * (r - k); /* offsets from the peak: no loss of precision far down the image */
  }
  if (sw <= 0) return 0;
  *row = k + swx / sw;
  *confidence = peak < 0 ? 0 : peak > 1 ? 1 : peak;
  return 1;
}

static int Extract(const povscan_image_band* band,
                   const povscan_extractor_params* params,
                   povscan_stripe_out* out) {
  if (band->last_row - band->first_row < 2) return 0; /* too few rows: no stripe anywhere */
  for (int u = 0; u < band->width; ++u)
    out->valid[u] = (uint8_t)Column(band, params, u, &out->row[u], &out->confidence[u]);
  return 0;
}

const povscan_extractor* povscan_extractor_entry(void) {
  static const povscan_extractor descriptor = {POVSCAN_EXTRACTOR_ABI_VERSION, Extract};
  return &descriptor;
}
