/* povscan_extractor_abi.h: the C ABI of a povscan stripe-extractor plug-in (docs/plugins.md).
 *
 * A plug-in is a shared library that exports one function, povscan_extractor_entry(), returning a
 * static descriptor: the ABI version it was built for and its extract function. povscan calls the
 * function once per camera image with a band of rows of the image and reads back, for every
 * sensor column, the subpixel row of the stripe centre, a validity flag and a confidence.
 *
 * povscan runs every plug-in in a separate host process (povscan_extractor_host), so a plug-in
 * that crashes or hangs stops the scan with a clear error instead of taking it down. The header
 * is self-contained C99 (no povscan headers): copy it next to your plug-in.
 *
 * Versioning: any change to a struct or function below bumps POVSCAN_EXTRACTOR_ABI_VERSION;
 * povscan refuses a plug-in whose descriptor carries another version.
 */
#ifndef POVSCAN_EXTRACTOR_ABI_H_
#define POVSCAN_EXTRACTOR_ABI_H_

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* The ABI version this header describes. */
#define POVSCAN_EXTRACTOR_ABI_VERSION 1u
/* The one symbol a plug-in exports (of type povscan_extractor_entry_fn). */
#define POVSCAN_EXTRACTOR_ENTRY "povscan_extractor_entry"

/* A band of rows of one camera image: single-channel float, linear irradiance, 1.0 = full scale
 * (after the scene's sensor model, if any). The stripe runs along the rows; each column u is one
 * sensor line across it. Row r of the image (first_row <= r <= last_row) starts at
 * pixels + (r - first_row) * row_stride; rows outside the band are not readable. */
typedef struct povscan_image_band {
  const float* pixels; /* the first pixel of row first_row */
  int64_t row_stride;  /* floats between the starts of two consecutive rows (>= width) */
  int32_t width;       /* columns (sensor columns u = 0 .. width-1) */
  int32_t height;      /* rows of the whole image */
  int32_t first_row;   /* the band: 0 <= first_row <= last_row < height */
  int32_t last_row;
} povscan_image_band;

/* The scene's `extractor:` settings (defaults in image_proc/stripe_extractor.h), for plug-ins that
 * want them; a plug-in may ignore any of them. */
typedef struct povscan_extractor_params {
  double min_peak;        /* a column whose peak (above background) is below this has no stripe */
  double background;      /* dark level subtracted before fitting; -1: estimate it per column */
  double cog_threshold;   /* centre of gravity: fraction of the peak subtracted as threshold */
  double edge_level;      /* dual edge: edge level as a fraction of the peak */
  double min_flank_ratio; /* both neighbours of the peak must reach this fraction of the peak */
  double steger_sigma_px; /* Steger: sigma of the Gaussian derivative kernels */
  int32_t window_px;      /* half-width, in rows, of the window around the peak */
  int32_t reserved;       /* 0 */
} povscan_extractor_params;

/* Where the plug-in writes its result: `width` entries each. povscan sets every valid[u] to 0,
 * row[u] to NaN and confidence[u] to 0 before the call. */
typedef struct povscan_stripe_out {
  double* row;        /* subpixel row of the stripe centre in image rows (centre of row 0 = 0);
                         must be finite and within [first_row - 0.5, last_row + 0.5] where valid */
  uint8_t* valid;     /* 1: a stripe was found in this column; 0: none */
  double* confidence; /* 0..1 where valid (povscan's built-ins give the peak intensity) */
  char* error;        /* a NUL-terminated message when extract fails (at most error_size bytes) */
  size_t error_size;
} povscan_stripe_out;

/* Extracts the stripe in every column of `band`; returns 0 on success, anything else on failure
 * (with a message in out->error). Called from one thread at a time per host process. */
typedef int (*povscan_extract_fn)(const povscan_image_band* band,
                                  const povscan_extractor_params* params,
                                  povscan_stripe_out* out);

/* The descriptor a plug-in returns. */
typedef struct povscan_extractor {
  uint32_t abi_version;       /* POVSCAN_EXTRACTOR_ABI_VERSION */
  povscan_extract_fn extract; /* the extractor */
} povscan_extractor;

/* The type of the entry symbol: returns a pointer to a descriptor that lives as long as the
 * library is loaded. */
typedef const povscan_extractor* (*povscan_extractor_entry_fn)(void);

#ifdef __cplusplus
}
#endif

#endif /* POVSCAN_EXTRACTOR_ABI_H_ */
