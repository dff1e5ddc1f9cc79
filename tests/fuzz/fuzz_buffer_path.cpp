/* SPDX-License-Identifier: LGPL-2.1-or-later */
/*
 * The elements' map code on any caps, video meta and memory: caps of a
 * format autoexposure or apriltag takes (also Bayer) at any width and height
 * (0, 1, huge), a buffer of one or two memories of any size, each allocated
 * exactly (ASan sees one byte past it), and a GstVideoMeta with any offsets
 * and strides. The code is the elements' own: autoexposure's gst_buffer_map
 * + ae_image_view(), apriltag's gst_video_frame_map + ae_video_frame_plane_fits().
 * Whatever they accept is then read the way the metering and libapriltag
 * read it (every row's ends, each whole row when it is cheap): libapriltag
 * is not instrumented, so its reads are made here, where ASan sees them.
 */
#include <gst/gst.h>
#include <gst/video/video.h>

#include <climits>
#include <cstring>

#include "fuzz_input.h"
#include "gst_fuzz.h"
#include "image_view_from_buffer.h"

namespace {

const char *const kFormats[] = {
	/* autoexposure and apriltag */
	"GRAY8", "I420", "NV12",
	/* autoexposure */
	"GRAY16_LE", "BGR", "RGB", "BGRx", "RGBx", "xRGB", "xBGR",
	/* apriltag */
	"YV12", "NV21", "Y41B", "Y42B", "Y444", "NV16", "NV61", "NV24", "A420", "YUV9", "YVU9",
};
const char *const kBayer[] = {"bggr", "rggb", "grbg", "gbrg"};
constexpr gsize kMaxMemory = 1 << 20;

int dimension(FuzzInput &in)
{
	static const int special[] = {0, 1, 2, 3, 7, 8, 64, 32767, 32768, 65535, 1 << 20, INT_MAX};
	const std::uint8_t tag = in.take<std::uint8_t>();
	if (tag & 1)
		return special[(tag >> 1) % (sizeof(special) / sizeof(special[0]))];
	return static_cast<int>(in.range(0, 700));
}

volatile unsigned sink;

/* Reads what a reader of @rows rows of @row_bytes, @stride apart, reads:
 * each row's first and last byte, the whole row when the total is small. */
void read_rows(const guint8 *data, gint stride, gsize row_bytes, gint rows)
{
	unsigned sum = 0;
	const bool whole = (guint64) row_bytes * rows <= (1u << 18);
	for (gint r = 0; r < rows; r++) {
		const guint8 *row = data + (gsize) r * stride;
		if (whole) {
			for (gsize b = 0; b < row_bytes; b++)
				sum += row[b];
		} else {
			sum += row[0] + row[row_bytes - 1];
		}
	}
	sink = sum;
}

void free_data(gpointer p)
{
	g_free(p);
}

GstMemory *exact_memory(gsize size, std::uint8_t fill)
{
	guint8 *data = static_cast<guint8 *>(g_malloc(size ? size : 1));
	memset(data, fill, size);
	return gst_memory_new_wrapped(GST_MEMORY_FLAG_READONLY, data, size, 0, size, data, free_data);
}

} // namespace

extern "C" int LLVMFuzzerInitialize(int *argc, char ***argv)
{
	gst_fuzz_init(argc, argv);
	return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t *data, std::size_t size)
{
	FuzzInput in(data, size);
	const bool bayer = in.range(0, 7) == 0;
	const std::uint32_t index = in.range(0, sizeof(kFormats) / sizeof(kFormats[0]) - 1);
	const char *format = bayer ? kBayer[in.range(0, 3)] : kFormats[index];
	const int width = dimension(in);
	const int height = dimension(in);
	GstCaps *caps = gst_caps_new_simple(bayer ? "video/x-bayer" : "video/x-raw", "format",
					    G_TYPE_STRING, format, "width", G_TYPE_INT, width,
					    "height", G_TYPE_INT, height, "framerate",
					    GST_TYPE_FRACTION, 30, 1, NULL);
	GstVideoInfo info;
	const bool have_info = !bayer && gst_video_info_from_caps(&info, caps);

	/* The memory: as the caps say, a little off, or anything. */
	gsize total;
	switch (in.range(0, 3)) {
	case 0:
		total = have_info ? GST_VIDEO_INFO_SIZE(&info) : 0;
		break;
	case 1:
		total = (have_info ? GST_VIDEO_INFO_SIZE(&info) : 0) + in.take<std::int8_t>();
		break;
	default:
		total = in.range(0, kMaxMemory);
	}
	if (total > kMaxMemory)
		total = in.range(0, kMaxMemory);
	GstBuffer *buf = gst_buffer_new();
	if (in.boolean() && total > 1) {
		const gsize first = in.range(1, static_cast<std::uint32_t>(total - 1));
		gst_buffer_append_memory(buf, exact_memory(first, 0x11));
		gst_buffer_append_memory(buf, exact_memory(total - first, 0x22));
	} else {
		gst_buffer_append_memory(buf, exact_memory(total, 0x33));
	}

	/* A video meta of the caps' format and size, with any layout. */
	if (have_info && in.boolean()) {
		gsize offset[GST_VIDEO_MAX_PLANES] = {};
		gint stride[GST_VIDEO_MAX_PLANES] = {};
		for (guint p = 0; p < GST_VIDEO_INFO_N_PLANES(&info); p++) {
			offset[p] = GST_VIDEO_INFO_PLANE_OFFSET(&info, p);
			stride[p] = GST_VIDEO_INFO_PLANE_STRIDE(&info, p);
			switch (in.range(0, 3)) {
			case 0:
				break;
			case 1:
				offset[p] += in.take<std::int16_t>();
				stride[p] += in.take<std::int16_t>();
				break;
			case 2:
				stride[p] = in.take<std::int32_t>();
				break;
			default:
				offset[p] = in.take<std::uint64_t>();
				stride[p] = in.take<std::int32_t>();
			}
		}
		gst_buffer_add_video_meta_full(buf, GST_VIDEO_FRAME_FLAG_NONE,
					       GST_VIDEO_INFO_FORMAT(&info), width, height,
					       GST_VIDEO_INFO_N_PLANES(&info), offset, stride);
	}

	/* autoexposure: the layout its caps give, the view over the mapped buffer. */
	AeFrameLayout layout;
	std::string why;
	if (ae_frame_layout_from_caps(caps, &layout, &why)) {
		GstMapInfo map;
		FUZZ_CHECK(gst_buffer_map(buf, &map, GST_MAP_READ));
		const autoexposure::ImageView view = ae_image_view(&layout, buf, &map, 16);
		if (view.valid()) {
			const gsize bpp = layout.format == autoexposure::PixelFormat::Gray16 ? 2
					  : layout.format == autoexposure::PixelFormat::Rgb24 ||
							  layout.format == autoexposure::PixelFormat::Bgr24
						  ? 3
					  : layout.format == autoexposure::PixelFormat::Gray8 ||
							  layout.format == autoexposure::PixelFormat::Bayer8
						  ? 1
						  : 4;
			FUZZ_CHECK(view.data >= map.data && view.stride_bytes > 0);
			read_rows(view.data, static_cast<gint>(view.stride_bytes), bpp * view.width,
				  view.height);
		}
		gst_buffer_unmap(buf, &map);
	}

	/* apriltag: its map, its check, then libapriltag's reads of the Y plane. */
	const bool apriltag_format = have_info && (index < 3 || index >= 10);
	GstVideoFrame frame;
	if (apriltag_format && gst_video_frame_map(&frame, &info, buf, GST_MAP_READ)) {
		const gint w = GST_VIDEO_FRAME_COMP_WIDTH(&frame, 0);
		if (ae_video_frame_plane_fits(&frame, 0, static_cast<gsize>(w)))
			read_rows(static_cast<const guint8 *>(GST_VIDEO_FRAME_PLANE_DATA(&frame, 0)),
				  GST_VIDEO_FRAME_PLANE_STRIDE(&frame, 0), static_cast<gsize>(w),
				  GST_VIDEO_FRAME_COMP_HEIGHT(&frame, 0));
		gst_video_frame_unmap(&frame);
	}

	gst_buffer_unref(buf);
	gst_caps_unref(caps);
	return 0;
}
