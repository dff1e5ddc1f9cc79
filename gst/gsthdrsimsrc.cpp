/* Placeholder until the simulated camera lands. */
#include "gsthdrsimsrc.h"
gboolean gst_element_register_hdrsimsrc (GstPlugin * plugin) { (void) plugin; return TRUE; }
