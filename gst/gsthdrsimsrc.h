/* SPDX-License-Identifier: LGPL-2.1-or-later */
#pragma once

#include <gst/gst.h>
#include <gst/base/gstpushsrc.h>

G_BEGIN_DECLS

#define GST_TYPE_HDR_SIM_SRC (gst_hdr_sim_src_get_type ())
G_DECLARE_FINAL_TYPE (GstHdrSimSrc, gst_hdr_sim_src, GST, HDR_SIM_SRC, GstPushSrc)

/**
 * GstHdrSimSrcResponse:
 * @GST_HDR_SIM_SRC_RESPONSE_LINEAR: code proportional to the signal
 * @GST_HDR_SIM_SRC_RESPONSE_GAMMA: signal^(1/2.2)
 * @GST_HDR_SIM_SRC_RESPONSE_SRGB: the sRGB transfer curve
 *
 * Tone curve of the simulated camera, applied before quantisation.
 */
typedef enum {
  GST_HDR_SIM_SRC_RESPONSE_LINEAR,
  GST_HDR_SIM_SRC_RESPONSE_GAMMA,
  GST_HDR_SIM_SRC_RESPONSE_SRGB,
} GstHdrSimSrcResponse;

#define GST_TYPE_HDR_SIM_SRC_RESPONSE (gst_hdr_sim_src_response_get_type ())
GType gst_hdr_sim_src_response_get_type (void);

/**
 * GstHdrSimSrcStackMode:
 * @GST_HDR_SIM_SRC_STACK_MODE_NEAREST: the real image closest to the setting
 * @GST_HDR_SIM_SRC_STACK_MODE_MERGE: a merged radiance map through the camera model
 *
 * How a `stack:` or `stack-seq:` scene becomes frames.
 */
typedef enum {
  GST_HDR_SIM_SRC_STACK_MODE_NEAREST,
  GST_HDR_SIM_SRC_STACK_MODE_MERGE,
} GstHdrSimSrcStackMode;

#define GST_TYPE_HDR_SIM_SRC_STACK_MODE (gst_hdr_sim_src_stack_mode_get_type ())
GType gst_hdr_sim_src_stack_mode_get_type (void);

GST_ELEMENT_REGISTER_DECLARE (hdrsimsrc);

G_END_DECLS
