/* SPDX-License-Identifier: LGPL-2.1-or-later */
#include "test_camera_object.h"

enum { PROP_0, PROP_EXPOSURE, PROP_GAIN, PROP_EXPOSURE_AUTO };

G_DEFINE_TYPE (TestCamera, test_camera, GST_TYPE_ELEMENT);

static void
test_camera_set_property (GObject * object, guint id, const GValue * value, GParamSpec * pspec)
{
  TestCamera *self = TEST_CAMERA (object);
  GST_OBJECT_LOCK (self);
  switch (id) {
    case PROP_EXPOSURE:{
      guint delay_ms = self->write_delay_ms;
      const gint64 end = g_get_monotonic_time () + 20 * G_TIME_SPAN_SECOND;
      GST_OBJECT_UNLOCK (self);
      if (delay_ms)
        g_usleep (delay_ms * 1000);
      GST_OBJECT_LOCK (self);
      self->blocked++;
      while (self->block_writes)
        if (!g_cond_wait_until (&self->released, GST_OBJECT_GET_LOCK (self), end))
          break;
      self->blocked--;
      self->writes++;
      if (self->write_mode == TEST_CAMERA_WRITES_IGNORED) {
        self->ignored++;
      } else if (self->write_mode == TEST_CAMERA_WRITES_CLAMPED
          && g_value_get_int (value) > self->real_max_us) {
        self->exposure_us = self->real_max_us;
        self->ignored++;
      } else {
        self->exposure_us = g_value_get_int (value);
      }
      break;
    }
    case PROP_GAIN:
      if (self->write_mode == TEST_CAMERA_WRITES_IGNORED)
        self->ignored++;
      else
        self->gain_db = g_value_get_float (value);
      break;
    case PROP_EXPOSURE_AUTO:
      self->exposure_auto = g_value_get_boolean (value);
      break;
    default:
      G_OBJECT_WARN_INVALID_PROPERTY_ID (object, id, pspec);
  }
  GST_OBJECT_UNLOCK (self);
}

static void
test_camera_get_property (GObject * object, guint id, GValue * value, GParamSpec * pspec)
{
  TestCamera *self = TEST_CAMERA (object);
  GST_OBJECT_LOCK (self);
  switch (id) {
    case PROP_EXPOSURE:
      g_value_set_int (value, self->exposure_us);
      break;
    case PROP_GAIN:
      g_value_set_float (value, self->gain_db);
      break;
    case PROP_EXPOSURE_AUTO:
      g_value_set_boolean (value, self->exposure_auto);
      break;
    default:
      G_OBJECT_WARN_INVALID_PROPERTY_ID (object, id, pspec);
  }
  GST_OBJECT_UNLOCK (self);
}

void
test_camera_release_writes (TestCamera * cam)
{
  GST_OBJECT_LOCK (cam);
  cam->block_writes = FALSE;
  g_cond_broadcast (&cam->released);
  GST_OBJECT_UNLOCK (cam);
}

static void
test_camera_finalize (GObject * object)
{
  g_cond_clear (&TEST_CAMERA (object)->released);
  G_OBJECT_CLASS (test_camera_parent_class)->finalize (object);
}

static void
test_camera_init (TestCamera * self)
{
  g_cond_init (&self->released);
  self->exposure_us = 1000;
  self->gain_db = 0.0f;
  self->exposure_auto = TRUE;
}

static void
test_camera_class_init (TestCameraClass * klass)
{
  GObjectClass *o = G_OBJECT_CLASS (klass);
  o->set_property = test_camera_set_property;
  o->get_property = test_camera_get_property;
  o->finalize = test_camera_finalize;
  g_object_class_install_property (o, PROP_EXPOSURE, g_param_spec_int ("exposure", "", "",
          1, 1000000, 1000, G_PARAM_READWRITE));
  g_object_class_install_property (o, PROP_GAIN, g_param_spec_float ("gain", "", "",
          0.0f, 30.0f, 0.0f, G_PARAM_READWRITE));
  g_object_class_install_property (o, PROP_EXPOSURE_AUTO, g_param_spec_boolean ("exposure-auto",
          "", "", TRUE, G_PARAM_READWRITE));
}

/* ---- fake v4l2src ---- */

typedef struct {
  GstElement parent;
  GstStructure *controls;
} FakeV4l2Src;

typedef struct {
  GstElementClass parent_class;
} FakeV4l2SrcClass;

static gpointer fake_v4l2src_parent_class;

static void
fake_v4l2src_set_property (GObject * object, guint id, const GValue * value, GParamSpec * pspec)
{
  FakeV4l2Src *self = (FakeV4l2Src *) object;
  (void) id;
  (void) pspec;
  GST_OBJECT_LOCK (self);
  if (self->controls)
    gst_structure_free (self->controls);
  self->controls = g_value_dup_boxed (value);
  GST_OBJECT_UNLOCK (self);
}

static void
fake_v4l2src_get_property (GObject * object, guint id, GValue * value, GParamSpec * pspec)
{
  FakeV4l2Src *self = (FakeV4l2Src *) object;
  (void) id;
  (void) pspec;
  GST_OBJECT_LOCK (self);
  g_value_set_boxed (value, self->controls);
  GST_OBJECT_UNLOCK (self);
}

static void
fake_v4l2src_finalize (GObject * object)
{
  FakeV4l2Src *self = (FakeV4l2Src *) object;
  if (self->controls)
    gst_structure_free (self->controls);
  G_OBJECT_CLASS (fake_v4l2src_parent_class)->finalize (object);
}

static void
fake_v4l2src_class_init (gpointer klass, gpointer data)
{
  GObjectClass *o = G_OBJECT_CLASS (klass);
  (void) data;
  fake_v4l2src_parent_class = g_type_class_peek_parent (klass);
  o->set_property = fake_v4l2src_set_property;
  o->get_property = fake_v4l2src_get_property;
  o->finalize = fake_v4l2src_finalize;
  g_object_class_install_property (o, 1, g_param_spec_boxed ("extra-controls", "", "",
          GST_TYPE_STRUCTURE, G_PARAM_READWRITE));
}

GType
fake_v4l2src_get_type (void)
{
  static GType type = 0;
  if (g_once_init_enter (&type)) {
    GType t = g_type_register_static_simple (GST_TYPE_ELEMENT, "GstV4l2Src",
        sizeof (FakeV4l2SrcClass), fake_v4l2src_class_init, sizeof (FakeV4l2Src), NULL,
        (GTypeFlags) 0);
    g_once_init_leave (&type, t);
  }
  return type;
}

GstStructure *
fake_v4l2src_controls (GstElement * e)
{
  GstStructure *s = NULL;
  g_object_get (e, "extra-controls", &s, NULL);
  return s;
}

gint
fake_v4l2src_control (GstElement * e, const char *name)
{
  gint v = -1;
  GstStructure *s = fake_v4l2src_controls (e);
  if (s) {
    if (!gst_structure_get_int (s, name, &v))
      v = -1;
    gst_structure_free (s);
  }
  return v;
}
