/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* The autoexposure-detections event helpers: round trip, and every kind of
 * malformed event rejected with a message and nothing half-parsed. */
#include <gtest/gtest.h>

#include <gst/gst.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "gst/autoexposure/detection-event.h"

namespace {

class DetectionEvent : public ::testing::Test
{
protected:
	static void SetUpTestSuite() { gst_init(nullptr, nullptr); }

	static GstAeDetectionBox square(double x, double y, double side, double confidence = 0.5,
					int id = 7)
	{
		GstAeDetectionBox box{};
		const double corners[8] = { x, y, x + side, y, x + side, y + side, x, y + side };
		for (int i = 0; i < 8; i++)
			box.corners[i] = corners[i];
		box.confidence = confidence;
		box.id = id;
		return box;
	}

	static GstAeDetections detections(std::vector<GstAeDetectionBox> &boxes)
	{
		GstAeDetections d{};
		d.pts = 40 * GST_MSECOND;
		d.running_time = 41 * GST_MSECOND;
		d.frame_width = 640;
		d.frame_height = 480;
		d.n_boxes = boxes.size();
		d.boxes = boxes.empty() ? nullptr : boxes.data();
		return d;
	}

	/* Parses an event made from @text; returns the error (empty when it parsed). */
	static std::string parse_text(const char *text)
	{
		GstStructure *s = gst_structure_from_string(text, nullptr);
		EXPECT_NE(s, nullptr) << text;
		if (!s)
			return "unparsable";
		GstEvent *event = gst_event_new_custom(GST_EVENT_CUSTOM_UPSTREAM, s);
		GstAeDetections out;
		gchar *error = nullptr;
		gboolean ok = gst_ae_detections_event_parse(event, &out, &error);
		std::string message = error ? error : "";
		g_free(error);
		if (ok) {
			EXPECT_TRUE(message.empty());
			gst_ae_detections_clear(&out);
		} else {
			EXPECT_FALSE(message.empty()) << "rejected without a message: " << text;
			EXPECT_EQ(out.boxes, nullptr);
			EXPECT_EQ(out.n_boxes, 0u);
		}
		gst_event_unref(event);
		return ok ? "" : message;
	}
};

TEST_F(DetectionEvent, RoundTripKeepsEveryField)
{
	std::vector<GstAeDetectionBox> boxes = { square(10, 20, 30, 0.25, 3),
						 square(100.5, 200.25, 12.75, 0.9, 11) };
	GstAeDetections in = detections(boxes);
	GstEvent *event = gst_ae_detections_event_new(&in);
	ASSERT_NE(event, nullptr);
	EXPECT_EQ(GST_EVENT_TYPE(event), GST_EVENT_CUSTOM_UPSTREAM);
	EXPECT_TRUE(gst_ae_event_is_detections(event));

	GstAeDetections out;
	gchar *error = nullptr;
	ASSERT_TRUE(gst_ae_detections_event_parse(event, &out, &error)) << error;
	EXPECT_EQ(out.pts, in.pts);
	EXPECT_EQ(out.running_time, in.running_time);
	EXPECT_EQ(out.frame_width, 640u);
	EXPECT_EQ(out.frame_height, 480u);
	ASSERT_EQ(out.n_boxes, 2u);
	for (unsigned b = 0; b < 2; b++) {
		for (int c = 0; c < 8; c++)
			EXPECT_DOUBLE_EQ(out.boxes[b].corners[c], boxes[b].corners[c]);
		EXPECT_DOUBLE_EQ(out.boxes[b].confidence, boxes[b].confidence);
		EXPECT_EQ(out.boxes[b].id, boxes[b].id);
	}
	gst_ae_detections_clear(&out);
	EXPECT_EQ(out.boxes, nullptr);
	gst_event_unref(event);
}

TEST_F(DetectionEvent, NoBoxesIsAValidEvent)
{
	std::vector<GstAeDetectionBox> none;
	GstAeDetections in = detections(none);
	GstEvent *event = gst_ae_detections_event_new(&in);
	ASSERT_NE(event, nullptr);
	GstAeDetections out;
	ASSERT_TRUE(gst_ae_detections_event_parse(event, &out, nullptr));
	EXPECT_EQ(out.n_boxes, 0u);
	gst_ae_detections_clear(&out);
	gst_event_unref(event);
}

TEST_F(DetectionEvent, NewRefusesInvalidDetections)
{
	const double nan = std::numeric_limits<double>::quiet_NaN();
	std::vector<GstAeDetectionBox> boxes = { square(10, 10, 20) };
	boxes[0].corners[3] = nan;
	GstAeDetections in = detections(boxes);
	gchar *error = nullptr;
	EXPECT_FALSE(gst_ae_detections_is_valid(&in, &error));
	EXPECT_NE(std::string(error).find("finite"), std::string::npos) << error;
	g_free(error);
	EXPECT_EQ(gst_ae_detections_event_new(&in), nullptr);

	boxes[0] = square(10, 10, 0); /* no area */
	EXPECT_EQ(gst_ae_detections_event_new(&in), nullptr);
	boxes[0] = square(700, 10, 20); /* right of a 640-wide frame */
	EXPECT_EQ(gst_ae_detections_event_new(&in), nullptr);
	boxes[0] = square(10, 10, 20, 1.5); /* confidence beyond 1 */
	EXPECT_EQ(gst_ae_detections_event_new(&in), nullptr);
	boxes[0] = square(-10, -10, 15); /* partly outside is fine: clipped by the receiver */
	GstEvent *partly = gst_ae_detections_event_new(&in);
	EXPECT_NE(partly, nullptr);
	if (partly)
		gst_event_unref(partly);

	std::vector<GstAeDetectionBox> many(GST_AE_DETECTIONS_MAX_BOXES + 1, square(1, 1, 2));
	GstAeDetections too_many = detections(many);
	EXPECT_EQ(gst_ae_detections_event_new(&too_many), nullptr);
	GstAeDetections empty_frame = detections(boxes);
	empty_frame.frame_width = 0;
	EXPECT_EQ(gst_ae_detections_event_new(&empty_frame), nullptr);
}

TEST_F(DetectionEvent, HandWrittenEventParses)
{
	/* What an application not linking the helpers might send. */
	EXPECT_EQ(parse_text("autoexposure-detections, frame-width=(uint)320, frame-height=(uint)240, "
			     "boxes=< [box, corners=< 1, 2, 30, 2, 30, 40, "
			     "1, 40 >] >"),
		  "");
}

TEST_F(DetectionEvent, MalformedEventsAreRejectedWithAMessage)
{
	const char *const bad[] = {
		/* no frame size */
		"autoexposure-detections, boxes=<>",
		/* frame size of the wrong type */
		"autoexposure-detections, frame-width=(string)big, frame-height=(uint)240, "
		"boxes=<>",
		/* empty frame */
		"autoexposure-detections, frame-width=(uint)0, frame-height=(uint)240, boxes=<>",
		/* no boxes field */
		"autoexposure-detections, frame-width=(uint)320, frame-height=(uint)240",
		/* a box that is not a structure */
		"autoexposure-detections, frame-width=(uint)320, frame-height=(uint)240, "
		"boxes=< 5 >",
		/* seven corners */
		"autoexposure-detections, frame-width=(uint)320, frame-height=(uint)240, "
		"boxes=< [box, corners=< 1, 2, 30, 2, 30, 40, 1 >] >",
		/* a corner that is a string */
		"autoexposure-detections, frame-width=(uint)320, frame-height=(uint)240, "
		"boxes=< [box, corners=< 1, 2, 30, 2, 30, 40, 1, (string)x >] >",
		/* negative size: all x equal */
		"autoexposure-detections, frame-width=(uint)320, frame-height=(uint)240, "
		"boxes=< [box, corners=< 5, 2, 5, 2, 5, 40, 5, 40 >] >",
		/* wholly below the frame */
		"autoexposure-detections, frame-width=(uint)320, frame-height=(uint)240, "
		"boxes=< [box, corners=< 1, 300, 30, 300, 30, 340, 1, 340 >] >",
		/* pts of the wrong type */
		"autoexposure-detections, pts=(string)now, frame-width=(uint)320, frame-height=(uint)240, "
		"boxes=<>",
		/* id that is not an integer */
		"autoexposure-detections, frame-width=(uint)320, frame-height=(uint)240, "
		"boxes=< [box, id=(string)a, corners=< 1, 2, 30, 2, 30, 40, 1, 40 >] >",
	};
	for (const char *text : bad)
		EXPECT_NE(parse_text(text), "") << "accepted: " << text;
}

TEST_F(DetectionEvent, OtherEventsAreNotDetections)
{
	GstEvent *other = gst_event_new_custom(GST_EVENT_CUSTOM_UPSTREAM,
					       gst_structure_new_empty("something-else"));
	EXPECT_FALSE(gst_ae_event_is_detections(other));
	GstAeDetections out;
	gchar *error = nullptr;
	EXPECT_FALSE(gst_ae_detections_event_parse(other, &out, &error));
	EXPECT_NE(error, nullptr);
	g_free(error);
	gst_event_unref(other);

	/* Right name, wrong direction. */
	GstEvent *downstream = gst_event_new_custom(
		GST_EVENT_CUSTOM_DOWNSTREAM, gst_structure_new_empty(GST_AE_DETECTIONS_EVENT_NAME));
	EXPECT_FALSE(gst_ae_event_is_detections(downstream));
	gst_event_unref(downstream);
	EXPECT_FALSE(gst_ae_event_is_detections(nullptr));
}

} // namespace
