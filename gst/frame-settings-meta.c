/* SPDX-License-Identifier: LGPL-2.1-or-later */
#include "gst/autoexposure/frame-settings-meta.h"

GType
gst_ae_frame_settings_meta_api_get_type (void)
{
  static GType type = 0;
  static const gchar *tags[] = { NULL };

  if (g_once_init_enter (&type)) {
    GType t = gst_meta_api_type_register ("GstAeFrameSettingsMetaAPI", tags);
    g_once_init_leave (&type, t);
  }
  return type;
}

static gboolean
frame_settings_meta_init (GstMeta * meta, gpointer params, GstBuffer * buffer)
{
  GstAeFrameSettingsMeta *m = (GstAeFrameSettingsMeta *) meta;

  (void) params;
  (void) buffer;
  m->exposure_us = 0.0;
  m->gain_db = 0.0;
  m->focus = 0.0;
  m->flags = 0;
  m->bit_depth = 0;
  return TRUE;
}

static gboolean
frame_settings_meta_transform (GstBuffer * dest, GstMeta * meta,
    GstBuffer * buffer, GQuark type, gpointer data)
{
  GstAeFrameSettingsMeta *src = (GstAeFrameSettingsMeta *) meta;
  GstAeFrameSettingsMeta *dst;

  (void) buffer;
  (void) type;
  (void) data;
  /* The settings describe the whole exposure, so they survive copies,
   * scaling and conversion alike. */
  dst = gst_buffer_add_ae_frame_settings_meta (dest, src->exposure_us,
      src->gain_db, src->focus, src->flags);
  if (dst == NULL)
    return FALSE;
  dst->bit_depth = src->bit_depth;
  return TRUE;
}

const GstMetaInfo *
gst_ae_frame_settings_meta_get_info (void)
{
  static const GstMetaInfo *info = NULL;

  if (g_once_init_enter ((GstMetaInfo **) & info)) {
    const GstMetaInfo *i =
        gst_meta_register (GST_AE_FRAME_SETTINGS_META_API_TYPE,
        "GstAeFrameSettingsMeta", sizeof (GstAeFrameSettingsMeta),
        frame_settings_meta_init, NULL, frame_settings_meta_transform);
    g_once_init_leave ((GstMetaInfo **) & info, (GstMetaInfo *) i);
  }
  return info;
}

GstAeFrameSettingsMeta *
gst_buffer_add_ae_frame_settings_meta (GstBuffer * buffer, gdouble exposure_us,
    gdouble gain_db, gdouble focus, guint flags)
{
  GstAeFrameSettingsMeta *m;

  g_return_val_if_fail (GST_IS_BUFFER (buffer), NULL);
  if (!gst_buffer_is_writable (buffer))
    return NULL;
  m = (GstAeFrameSettingsMeta *) gst_buffer_add_meta (buffer,
      GST_AE_FRAME_SETTINGS_META_INFO, NULL);
  if (m == NULL)
    return NULL;
  m->exposure_us = exposure_us;
  m->gain_db = gain_db;
  m->focus = focus;
  m->flags = flags;
  return m;
}
