/* SPDX-License-Identifier: LGPL-2.1-or-later */
#ifndef __GST_AE_FRAME_SETTINGS_META_H__
#define __GST_AE_FRAME_SETTINGS_META_H__

#include <gst/gst.h>

G_BEGIN_DECLS

#if defined(BUILDING_GST_AUTOEXPOSURE)
#define GST_AE_API __attribute__((visibility("default")))
#else
#define GST_AE_API
#endif

/**
 * GstAeFrameSettingsMeta:
 * @meta: parent #GstMeta
 * @exposure_us: shutter time the frame was really taken with, µs
 * @gain_db: analogue gain the frame was really taken with, dB
 * @focus: focus position, source units
 * @flags: #GstAeFrameSettingsFlags
 * @bit_depth: significant bits of a 16-bit sample (0: unknown, take all 16)
 *
 * What a frame was taken with. A source that knows it (hdrsimsrc) attaches
 * it; autoexposure trusts it over its own request history and adds one,
 * from that history, to every buffer that has none.
 */
typedef struct {
  GstMeta meta;
  gdouble exposure_us;
  gdouble gain_db;
  gdouble focus;
  guint flags;
  guint bit_depth;
} GstAeFrameSettingsMeta;

typedef enum {
  GST_AE_FRAME_SETTINGS_FLAG_NONE = 0,
  /* The settings come from the source itself, not from a request history. */
  GST_AE_FRAME_SETTINGS_FLAG_FROM_SOURCE = (1 << 0),
  /* A frame taken only to probe a setting (searching controllers). */
  GST_AE_FRAME_SETTINGS_FLAG_PROBE = (1 << 1),
} GstAeFrameSettingsFlags;

GST_AE_API GType gst_ae_frame_settings_meta_api_get_type (void);
GST_AE_API const GstMetaInfo *gst_ae_frame_settings_meta_get_info (void);

#define GST_AE_FRAME_SETTINGS_META_API_TYPE (gst_ae_frame_settings_meta_api_get_type ())
#define GST_AE_FRAME_SETTINGS_META_INFO (gst_ae_frame_settings_meta_get_info ())

#define gst_buffer_get_ae_frame_settings_meta(b) \
  ((GstAeFrameSettingsMeta *) gst_buffer_get_meta ((b), GST_AE_FRAME_SETTINGS_META_API_TYPE))

/* Adds the meta to a writable buffer; returns it, or NULL when @buffer is not writable. */
GST_AE_API GstAeFrameSettingsMeta *gst_buffer_add_ae_frame_settings_meta (GstBuffer * buffer,
    gdouble exposure_us, gdouble gain_db, gdouble focus, guint flags);

G_END_DECLS

#endif /* __GST_AE_FRAME_SETTINGS_META_H__ */
