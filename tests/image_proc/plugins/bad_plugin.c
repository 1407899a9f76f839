/* Test-only broken stripe-extractor plug-ins (tests/image_proc/extractor_plugin_test.cc,
 * tests/apps/plugin_test.sh), one per BAD_* definition:
 *   BAD_WRONG_ABI  a descriptor of ABI version 999
 *   BAD_NO_ENTRY   no povscan_extractor_entry symbol
 *   BAD_NAN        a valid column whose row is NaN
 *   BAD_OUT_OF_RANGE  a valid column 10 rows below the image
 *   BAD_CRASH      a segmentation fault inside extract
 *   BAD_HANG       extract never returns
 *   BAD_FAIL       extract returns 7 with a message */
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <unistd.h>

#include "povscan_extractor_abi.h"

static int Extract(const povscan_image_band* band,
                   const povscan_extractor_params* params,
                   povscan_stripe_out* out) {
  (void)params;
  for (int u = 0; u < band->width; ++u) {
    out->valid[u] = 1;
    out->row[u] = 0.5 * (band->first_row + band->last_row);
    out->confidence[u] = 0.5;
  }
#if defined(BAD_NAN)
  out->row[3] = NAN;
#elif defined(BAD_OUT_OF_RANGE)
  out->row[5] = band->height + 10;
#elif defined(BAD_CRASH)
  volatile int* nowhere = (volatile int*)0;
  *nowhere = 1;
#elif defined(BAD_HANG)
  for (;;) sleep(1);
#elif defined(BAD_FAIL)
  snprintf(out->error,
           out->error_size,
           "no stripe model for a band of %d rows",
           band->last_row - band->first_row + 1);
  return 7;
#endif
  return 0;
}

#if defined(BAD_NO_ENTRY)
const povscan_extractor* some_other_entry(void) {
#else
const povscan_extractor* povscan_extractor_entry(void) {
#endif
#if defined(BAD_WRONG_ABI)
  static const povscan_extractor d = {999u, Extract};
#else
  static const povscan_extractor d = {POVSCAN_EXTRACTOR_ABI_VERSION, Extract};
#endif
  return &d;
}
