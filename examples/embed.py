#!/usr/bin/python3
# SPDX-License-Identifier: LGPL-2.1-or-later
"""Run a pipeline with the autoexposure element and print its bus messages.

    embed.py                     runs "hdrsimsrc num-buffers=120 ! autoexposure ! fakesink"
    embed.py 'PIPELINE'          runs a gst-launch-1.0 style description instead
    embed.py --apriltag          also prints every `apriltag` message: each
                                 detection's id, family and corners; without a
                                 PIPELINE runs hdrsimsrc with a tag in view
                                 through autoexposure and apriltag
    embed.py --aravis-fake       drives Aravis' in-process fake camera (Fake_1),
                                 which needs arv_enable_interface("Fake") in this
                                 process (gir1.2-aravis-0.8); every other Aravis
                                 interface is disabled, so no camera name can
                                 start GigE Vision discovery; a PIPELINE may follow

Run from a build tree with the plugin on the path:
    GST_PLUGIN_PATH=build/gst examples/embed.py

The system python3 (with python3-gi) is used: a virtualenv or pyenv python
needs PyGObject installed in it. Reading the `detections` list of an
`apriltag` message (a GstValueList) needs the GStreamer Python overrides,
Debian's python3-gst-1.0 (scripts/setup.sh installs it). Each `autoexposure`
element message is printed with all its fields (docs/elements.md): frame,
running-time, algorithm, exposure (µs) / gain (dB) / focus the frame was
taken with, requested-exposure / -gain / -focus, metric, mean, saturated,
state (searching, converged, locked, probing), targets, process-time (ns)
and the rest. Ctrl-C sends EOS so the pipeline ends cleanly (twice: stops at
once). Exit status: 0 after EOS, 1 on error.
"""

import signal
import sys

import gi

gi.require_version("Gst", "1.0")
gi.require_version("GLib", "2.0")
from gi.repository import GLib, Gst  # noqa: E402

DEFAULT_PIPELINE = "hdrsimsrc num-buffers=120 ! autoexposure ! fakesink"
ARAVIS_FAKE_PIPELINE = (
    "aravissrc camera-name=Fake_1 do-timestamp=true num-buffers=100 "
    "! video/x-raw,format=GRAY8,width=512,height=512 ! autoexposure ! fakesink"
)
APRILTAG_PIPELINE = (
    'hdrsimsrc num-buffers=60 target="tag,id=3,x=0.5,y=0.5,size=0.3" '
    "! video/x-raw,format=GRAY8,width=640,height=480 "
    "! autoexposure algorithm=detection-focus ! queue ! apriltag ! fakesink"
)


def text_of(value):
    """A field's value as gst-launch-1.0 would roughly print it."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return f"{value:.6g}"
    return str(value)


def describe(s):
    """One line from an `autoexposure` message structure: every field, in order."""
    fields = " ".join(f"{s.nth_field_name(i)}={text_of(s.get_value(s.nth_field_name(i)))}"
                      for i in range(s.n_fields()))
    return f"autoexposure {fields}"


def describe_tags(s):
    """Lines from an `apriltag` message: the frame, then each detection's id,
    family and four corners (x y in pixels, the library's order)."""
    # A GstValueList of GstStructure: without python3-gst-1.0's overrides
    # get_value raises "TypeError: unknown type GstValueList".
    detections = s.get_value("detections")
    ok, frame = s.get_uint64("frame")
    lines = [f"apriltag frame={frame if ok else '?'} detections={len(detections)}"]
    for d in detections:
        c = d.get_value("corners")
        corners = " ".join(f"({c[i]:.1f},{c[i + 1]:.1f})" for i in range(0, len(c), 2))
        lines.append(f"  tag id={d.get_value('id')} family={d.get_string('family')} "
                     f"corners={corners}")
    return lines


def enable_only_aravis_fake(aravis):
    """Only the in-process Fake interface: a camera name it does not know (a
    typo in a PIPELINE given here) would otherwise go on to GigE Vision,
    which looks it up as a host name and then broadcasts discovery on every
    network interface."""
    for i in range(aravis.get_n_interfaces()):
        interface_id = aravis.get_interface_id(i)
        if interface_id == "Fake":
            aravis.enable_interface(interface_id)
        else:
            aravis.disable_interface(interface_id)


class App:
    def __init__(self, description, tags=False):
        self.description = description
        self.tags = tags
        self.loop = GLib.MainLoop()
        self.exit_status = 0
        self.interrupted = False
        self.pipeline = Gst.parse_launch(description)

    def on_message(self, bus, msg):
        t = msg.type
        if t == Gst.MessageType.ELEMENT and msg.has_name("autoexposure"):
            print(describe(msg.get_structure()), flush=True)
        elif t == Gst.MessageType.ELEMENT and self.tags and msg.has_name("apriltag"):
            try:
                lines = describe_tags(msg.get_structure())
            except TypeError as e:
                print(f"cannot read the detections ({e}): the GStreamer Python overrides "
                      "are missing (Debian: apt-get install python3-gst-1.0)", file=sys.stderr)
                self.exit_status = 1
                self.loop.quit()
                return True
            print("\n".join(lines), flush=True)
        elif t == Gst.MessageType.WARNING:
            err, _debug = msg.parse_warning()
            print(f"warning from {msg.src.get_name()}: {err.message}", file=sys.stderr)
        elif t == Gst.MessageType.ERROR:
            err, debug = msg.parse_error()
            print(f"error from {msg.src.get_name()}: {err.message}", file=sys.stderr)
            if debug:
                print(f"  ({debug})", file=sys.stderr)
            self.exit_status = 1
            self.loop.quit()
        elif t == Gst.MessageType.EOS:
            print("end of stream")
            self.loop.quit()
        return True

    def on_sigint(self):
        """Ctrl-C: let the stream end through EOS, so sinks finish cleanly; twice: stop now."""
        if self.interrupted:
            print("interrupted again: stopping", file=sys.stderr)
            self.loop.quit()
        else:
            print("interrupted: sending EOS (Ctrl-C again to stop at once)", file=sys.stderr)
            self.pipeline.send_event(Gst.Event.new_eos())
            self.interrupted = True
        return GLib.SOURCE_CONTINUE

    def run(self):
        bus = self.pipeline.get_bus()
        bus.add_signal_watch()
        bus.connect("message", self.on_message)
        sigint = GLib.unix_signal_add(GLib.PRIORITY_DEFAULT, signal.SIGINT, self.on_sigint)

        print(f"running: {self.description}")
        if self.pipeline.set_state(Gst.State.PLAYING) == Gst.StateChangeReturn.FAILURE:
            # The reason, when there is one, is an error message on the bus.
            msg = bus.pop_filtered(Gst.MessageType.ERROR)
            if msg:
                self.on_message(bus, msg)
            else:
                print("cannot start the pipeline", file=sys.stderr)
            self.exit_status = 1
        else:
            self.loop.run()

        GLib.source_remove(sigint)
        self.pipeline.set_state(Gst.State.NULL)
        bus.remove_signal_watch()
        return self.exit_status


def main(argv):
    Gst.init(None)
    args = argv[1:]
    aravis_fake = tags = False
    while args and args[0] in ("--aravis-fake", "--apriltag"):
        aravis_fake |= args[0] == "--aravis-fake"
        tags |= args[0] == "--apriltag"
        args = args[1:]
    if len(args) > 1 or (args and args[0].startswith("-")):
        print(f"usage: {argv[0]} [--aravis-fake] [--apriltag] ['PIPELINE DESCRIPTION']",
              file=sys.stderr)
        return 2
    description = DEFAULT_PIPELINE
    if aravis_fake:
        gi.require_version("Aravis", "0.8")
        from gi.repository import Aravis
        enable_only_aravis_fake(Aravis)
        description = ARAVIS_FAKE_PIPELINE
        if tags:
            description = description.replace("! fakesink", "! queue ! apriltag ! fakesink")
    elif tags:
        description = APRILTAG_PIPELINE
    if args:
        description = args[0]

    try:
        app = App(description, tags)
    except GLib.Error as e:
        print(f'cannot build "{description}": {e.message}', file=sys.stderr)
        if e.matches(Gst.parse_error_quark(), Gst.ParseError.NO_SUCH_ELEMENT):
            print("(is GST_PLUGIN_PATH set to the directory of libgstautoexposure.so?)",
                  file=sys.stderr)
        return 1
    return app.run()


if __name__ == "__main__":
    sys.exit(main(sys.argv))
