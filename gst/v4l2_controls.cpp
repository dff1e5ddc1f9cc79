/* SPDX-License-Identifier: LGPL-2.1-or-later */
#include "v4l2_controls.h"

#include <cstring>

#ifdef __linux__
#include <linux/videodev2.h>
#include <sys/ioctl.h>
#endif

namespace {

#ifdef __linux__
struct NamedControl {
  const char *name;  /* as v4l2src names it in extra-controls */
  unsigned id;
};

const NamedControl kControls[] = {
  {"exposure_time_absolute", V4L2_CID_EXPOSURE_ABSOLUTE},
  {"auto_exposure", V4L2_CID_EXPOSURE_AUTO},
  {"gain", V4L2_CID_GAIN},
  {"analogue_gain", V4L2_CID_ANALOGUE_GAIN},
  {"gain_automatic", V4L2_CID_AUTOGAIN},
  {"focus_absolute", V4L2_CID_FOCUS_ABSOLUTE},
  {"focus_automatic_continuous", V4L2_CID_FOCUS_AUTO},
};
#endif

}  // namespace

/* v4l2src's open device, or -1. */
static gint
device_fd (GstElement * v4l2src)
{
  GParamSpec *p = g_object_class_find_property (G_OBJECT_GET_CLASS (v4l2src), "device-fd");
  if (p == NULL || p->value_type != G_TYPE_INT || !(p->flags & G_PARAM_READABLE))
    return -1;
  gint fd = -1;
  g_object_get (v4l2src, "device-fd", &fd, NULL);
  return fd;
}

gboolean
ae_v4l2_has_device (GstElement * v4l2src)
{
  return device_fd (v4l2src) >= 0;
}

gboolean
ae_v4l2_query_control (GstElement * v4l2src, const char *name, AeV4l2Control * out)
{
#ifdef __linux__
  unsigned id = 0;
  for (const NamedControl &c : kControls)
    if (std::strcmp (c.name, name) == 0)
      id = c.id;
  if (id == 0)
    return FALSE;
  const gint fd = device_fd (v4l2src);
  if (fd < 0)
    return FALSE;
  struct v4l2_queryctrl q;
  std::memset (&q, 0, sizeof q);
  q.id = id;
  if (ioctl (fd, VIDIOC_QUERYCTRL, &q) != 0 || (q.flags & V4L2_CTRL_FLAG_DISABLED))
    return FALSE;
  struct v4l2_control c;
  std::memset (&c, 0, sizeof c);
  c.id = id;
  if (ioctl (fd, VIDIOC_G_CTRL, &c) != 0)
    c.value = q.default_value;
  out->minimum = q.minimum;
  out->maximum = q.maximum;
  out->value = c.value;
  return TRUE;
#else
  (void) v4l2src;
  (void) name;
  (void) out;
  return FALSE;
#endif
}
