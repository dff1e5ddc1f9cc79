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
    case PROP_EXPOSURE:
      self->exposure_us = g_value_get_int (value);
      self->writes++;
      break;
    case PROP_GAIN:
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

static void
test_camera_init (TestCamera * self)
{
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
  g_object_class_install_property (o, PROP_EXPOSURE, g_param_spec_int ("exposure", "", "",
          1, 1000000, 1000, G_PARAM_READWRITE));
  g_object_class_install_property (o, PROP_GAIN, g_param_spec_float ("gain", "", "",
          0.0f, 30.0f, 0.0f, G_PARAM_READWRITE));
  g_object_class_install_property (o, PROP_EXPOSURE_AUTO, g_param_spec_boolean ("exposure-auto",
          "", "", TRUE, G_PARAM_READWRITE));
}
