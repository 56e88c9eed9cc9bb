#!/usr/bin/env python3
"""Checks a skyfleet Rerun blueprint (NAME.rbl) against its recording (NAME.mcap) with Rerun 0.41.

1. The file itself: the RRD framing, one blueprint store whose application id is the one the
   viewer gives NAME.mcap, every chunk readable by pyarrow, the views (map, 3D, text log,
   dataframe, time series) and their per-aircraft overrides pointing at topics of the recording,
   the containers and the viewport consistent, and the time panel's timeline.
2. `rerun rrd verify` and `rerun rrd print` (Rerun's own decoder).
3. The real viewer, headless: `rerun --headless NAME.mcap -` with the blueprint on stdin, then
   over the viewer's control API: the views it shows must be the blueprint's (not the default
   single map), healthy (no visualizer reports), and the screenshot not blank.

Why stdin: Rerun 0.41 loads `.rrd`/`.rbl` files named on the command line through its
"Viewer catalog" (on by default), where a blueprint becomes the default of a catalog dataset of
that application id, while `.mcap` files are imported directly; so `rerun NAME.mcap NAME.rbl`
shows the default layout. Blueprints streamed in (stdin, gRPC, HTTP) are applied to the
recording with the same application id. `--mode args` checks the command-line form instead,
`--mode convert` the catalog route (`rerun mcap convert --application-id`, then both files).

Usage: check.py NAME.mcap NAME.rbl OUT.png [--default-png DEFAULT.png] [--plots 4]
Needs rerun-sdk==0.41.* (with pyarrow) and, headless, a Vulkan driver (Mesa lavapipe:
`apt-get install mesa-vulkan-drivers`); WGPU_BACKEND defaults to vulkan.
"""

import argparse
import io
import os
import socket
import struct
import signal
import subprocess
import sys
import tempfile
import time
from collections import Counter
from pathlib import Path

import pyarrow.ipc as ipc

STATE_COMPONENT = "skyfleet.AircraftState:message"
FAILURES = []


def check(ok, what):
    print(("ok   " if ok else "FAIL ") + what, flush=True)
    if not ok:
        FAILURES.append(what)
    return ok


# --- the file ---------------------------------------------------------------------------------

def varint(buf, i):
    value = shift = 0
    while True:
        byte = buf[i]
        i += 1
        value |= (byte & 0x7F) << shift
        shift += 7
        if byte < 0x80:
            return value, i


def proto_fields(buf):
    """Protobuf wire fields: {number: [values]} (varints as int, the rest as bytes)."""
    out, i = {}, 0
    while i < len(buf):
        key, i = varint(buf, i)
        number, wire = key >> 3, key & 7
        if wire == 0:
            value, i = varint(buf, i)
        elif wire == 1:
            value, i = buf[i:i + 8], i + 8
        elif wire == 2:
            n, i = varint(buf, i)
            value, i = buf[i:i + n], i + n
        elif wire == 5:
            value, i = buf[i:i + 4], i + 4
        else:
            raise ValueError(f"wire type {wire}")
        out.setdefault(number, []).append(value)
    return out


def store_id(buf):
    fields = proto_fields(buf)
    app = proto_fields(fields[3][0])[1][0].decode() if 3 in fields else None
    return fields.get(1, [0])[0], fields.get(2, [b""])[0].decode(), app


def read_rrd(path):
    data = Path(path).read_bytes()
    if data[:4] != b"RRF2":
        raise ValueError("not an RRD file")
    end = len(data) - 32
    if data[end + 20:end + 28] != b"RRF2FOOT":
        end = len(data)
    messages, at = [], 12
    while at < end:
        kind, length = struct.unpack_from("<QQ", data, at)
        messages.append((kind, data[at + 16:at + 16 + length]))
        at += 16 + length
    return data[4:8], messages


def decode_chunk(arrow_msg):
    fields = proto_fields(arrow_msg)
    payload = fields[5][0]
    if fields.get(2, [1])[0] == 2:
        import lz4.block
        payload = lz4.block.decompress(payload, uncompressed_size=fields[3][0])
    table = ipc.open_stream(io.BytesIO(payload)).read_all()
    entity = table.schema.metadata[b"rerun:entity_path"].decode()
    values = {name: table.column(name).to_pylist()[0] for name in table.column_names if ":" in name}
    return store_id(fields[1][0]), entity, values


def application_id_for(mcap):
    """The viewer's id for a file it opens (see record::blueprint::application_id_for)."""
    stem = Path(mcap).stem.replace(".", "_")
    valid = all(c.isascii() and (c.isalnum() or c in "_- []:") for c in stem) and len(stem) <= 180
    return stem if valid else None


def check_file(args):
    version, messages = read_rrd(args.rbl)
    check(version[:2] == bytes([0, 41]), f"stream version {list(version)}")
    kinds = [kind for kind, _ in messages]
    check(kinds[0] == 1 and kinds[-2:] == [3, 0] and 2 in kinds and set(kinds[1:-2]) <= {1, 2},
          f"framing: SetStoreInfo, {kinds.count(2)} ArrowMsg, BlueprintActivationCommand, End")
    info = proto_fields(proto_fields(messages[0][1])[2][0])
    kind, recording, app = store_id(info[2][0])
    expected_app = args.application_id or application_id_for(args.mcap)
    check(kind == 2, "the store is a blueprint")
    if expected_app:
        check(app == expected_app, f"application id {app!r} is the viewer's for {Path(args.mcap).name} ({expected_app!r})")
    activation = proto_fields(messages[-2][1])
    check(activation.get(2) == [1] and activation.get(3) == [1], "activation: make_active and make_default")
    check(store_id(activation[1][0]) == (kind, recording, app), "activation names the same store")

    entities = {}
    for kind_, body in messages:
        if kind_ == 2:
            sid, entity, values = decode_chunk(body)
            if sid != (kind, recording, app):
                check(False, f"chunk {entity} is in the blueprint store")
            entities.setdefault(entity, {}).update(values)
    check(bool(entities), f"{kinds.count(2)} chunks of {len(entities)} entities decoded with pyarrow")

    views = {e: v for e, v in entities.items() if e.count("/") == 2 and e.startswith("/view/")}
    classes = Counter(v["ViewBlueprint:class_identifier"][0] for v in views.values())
    for cls, n in [("Map", 1), ("3D", 1), ("TextLog", 1), ("Dataframe", 1), ("TimeSeries", args.plots)]:
        check(classes[cls] == n, f"{n} {cls} view(s): {classes[cls]}")

    topics = mcap_topics(args.mcap)
    for path, view in views.items():
        if view["ViewBlueprint:class_identifier"][0] != "TimeSeries":
            continue
        lines = [(e, v) for e, v in entities.items()
                 if e.startswith(path + "/ViewContents/overrides/") and "VisualizerInstruction:component_map" in v]
        maps = [m for _, v in lines for m in v["VisualizerInstruction:component_map"]]
        name = view["ViewBlueprint:display_name"][0]
        selectors = sorted({m["selector"] for m in maps})
        ok = bool(lines) and all(m["source_component"] == STATE_COMPONENT and m["target"] == "Scalars:scalars" for m in maps)
        check(ok, f"'{name}': {len(lines)} lines, {STATE_COMPONENT} {selectors}")
        targets = {e.split("/overrides")[1].split("/visualizers")[0] for e, _ in lines}
        missing = sorted(t for t in targets if t not in topics)
        check(not missing, f"'{name}': every plotted entity is a topic of the recording {missing or ''}")

    containers = {e: v for e, v in entities.items() if e.startswith("/container/")}
    root = entities.get("/viewport", {}).get("ViewportBlueprint:root_container", [None])[0]
    root_path = "/container/" + uuid_text(root) if root else None
    check(root_path in containers, "the viewport's root container exists")
    referenced = [c for v in containers.values() for c in v["ContainerBlueprint:contents"]]
    check(all("/" + c in entities for c in referenced), f"containers hold {len(referenced)} existing views/containers")
    timeline = entities.get("/time_panel", {}).get("TimePanelBlueprint:timeline", [None])[0]
    check(timeline == args.timeline, f"time panel timeline {timeline!r}")
    return expected_app


def uuid_text(bytes_list):
    h = bytes(bytes_list).hex()
    return f"{h[:8]}-{h[8:12]}-{h[12:16]}-{h[16:20]}-{h[20:]}"


def mcap_topics(path):
    from mcap.reader import make_reader
    with open(path, "rb") as f:
        summary = make_reader(f).get_summary()
    return {channel.topic for channel in summary.channels.values()} if summary else set()


def check_rerun_cli(args):
    verify = subprocess.run([args.rerun, "rrd", "verify", args.rbl], capture_output=True, text=True)
    check(verify.returncode == 0, "rerun rrd verify: " + (verify.stderr.strip().splitlines() or ["?"])[-1])
    printed = subprocess.run([args.rerun, "rrd", "print", args.rbl], capture_output=True, text=True).stdout
    for entity, column in [("/viewport", "ViewportBlueprint:root_container"), ("/time_panel", "TimePanelBlueprint:timeline")]:
        check(f"- {entity} - data columns: [{column}" in printed, f"rerun rrd print lists {entity} with {column}")


# --- the viewer -------------------------------------------------------------------------------

def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class Viewer:
    """A headless viewer on a free port with the recording and (on stdin or as an argument) the blueprint."""

    def __init__(self, args, rbl, mode, rrd=None):
        from rerun.experimental import ViewerClient
        self.port = free_port()
        env = dict(os.environ)
        env.setdefault("WGPU_BACKEND", "vulkan")
        command = [args.rerun, "--headless", "--port", str(self.port), "--window-size", args.window_size]
        stdin = subprocess.DEVNULL
        if mode == "convert":
            pass  # files are opened below, through the viewer catalog
        elif rbl and mode == "stdin":
            command += [args.mcap, "-"]
            stdin = open(rbl, "rb")
        else:
            command += [args.mcap] + ([rbl] if rbl else [])
        self.log = tempfile.NamedTemporaryFile(prefix="rerun-viewer-", suffix=".log", delete=False)
        # Its own process group: the `rerun` entry point is a Python script that starts the
        # native viewer as a child, and close() must end both.
        self.process = subprocess.Popen(command, stdin=stdin, stdout=self.log, stderr=subprocess.STDOUT, env=env,
                                        start_new_session=True)
        deadline = time.time() + 30
        while True:
            try:
                self.client = ViewerClient(f"rerun+http://127.0.0.1:{self.port}/proxy")
                self.client.get_state()
                break
            except Exception:
                if time.time() > deadline or self.process.poll() is not None:
                    self.close()
                    raise RuntimeError(f"the viewer did not come up; see {self.log.name}")
                time.sleep(0.5)
        if mode == "convert":
            # The blueprint first: it becomes the default blueprint of the catalog dataset named
            # after its application id, which the recording then joins.
            for path in ([rbl] if rbl else []) + [rrd]:
                self.client.open(str(Path(path).resolve()))

    def wait_loaded(self, end_ns, timeout):
        """Waits until the recording is there and its message_log_time reaches the file's end."""
        deadline = time.time() + timeout
        while True:
            state = self.client.get_state()
            recording = next((r for r in state.recordings if r.store_id == state.active_recording), None)
            ends = [t.end for t in recording.timelines if t.name == "message_log_time"] if recording else []
            if ends and ends[0] is not None and ends[0] >= end_ns and state.views:
                return state, recording
            if time.time() > deadline:
                return state, recording
            time.sleep(0.5)

    def close(self):
        """Ends the viewer and every process it started (its whole process group)."""
        for sig, wait_s in ((signal.SIGTERM, 10), (signal.SIGKILL, None)):
            try:
                os.killpg(self.process.pid, sig)
            except ProcessLookupError:
                break
            try:
                self.process.wait(timeout=wait_s)
                # The group may outlive its leader: make sure no child is left.
                os.killpg(self.process.pid, signal.SIGKILL)
            except (subprocess.TimeoutExpired, ProcessLookupError):
                pass
            else:
                break


def mcap_end_ns(path):
    from mcap.reader import make_reader
    with open(path, "rb") as f:
        summary = make_reader(f).get_summary()
    return summary.statistics.message_end_time


def screenshot(viewer, recording, out):
    """Pauses in the middle of the flight (deterministic picture), then saves the window."""
    times = [t for t in recording.timelines if t.name == "message_log_time"][0] if recording else None
    if times and times.start is not None:
        try:
            import numpy as np
            middle = np.datetime64(times.start + (times.end - times.start) // 2, "ns")
            viewer.client.set_time("message_log_time", timestamp=middle, play_state="paused")
        except Exception as e:  # the picture is still useful while playing
            print(f"note: could not pause the time cursor: {e}")
    time.sleep(1.0)
    viewer.client.save_screenshot(str(Path(out).resolve()))


def image_stats(path):
    from PIL import Image, ImageStat
    image = Image.open(path).convert("L")
    stat = ImageStat.Stat(image)
    histogram = image.histogram()
    lit = sum(histogram[40:]) / max(1, sum(histogram))
    return image.size, stat.stddev[0], lit


def convert(args, app):
    rrd = Path(tempfile.mkdtemp(prefix="skyfleet-rerun-check-")) / (Path(args.mcap).stem + ".rrd")
    done = subprocess.run([args.rerun, "mcap", "convert", args.mcap, "--application-id", app, "-o", str(rrd)],
                          capture_output=True, text=True)
    check(done.returncode == 0, f"rerun mcap convert --application-id {app} → {rrd}")
    return rrd


def check_viewer(args, expected_app):
    end_ns = mcap_end_ns(args.mcap)
    rrd = convert(args, expected_app or Path(args.mcap).stem) if args.mode == "convert" else None
    viewer = Viewer(args, args.rbl, args.mode, rrd)
    try:
        state, recording = viewer.wait_loaded(end_ns, args.timeout)
        check(recording is not None, f"the viewer opened {Path(args.mcap).name} as {recording.store_id if recording else None}")
        if recording and expected_app and args.mode != "convert":  # catalog recordings take the dataset's id
            check(f":{expected_app}:" in recording.store_id, f"the recording's application id is {expected_app!r}")
        loaded = [t.end for t in recording.timelines if t.name == "message_log_time"] if recording else []
        check(bool(loaded) and loaded[0] is not None and loaded[0] >= end_ns, "the whole recording loaded")
        classes = Counter(v.view_class for v in state.views)
        print(f"     views: {[(v.view_class, v.name) for v in state.views]}")
        wanted = {"Map": 1, "3D": 1, "TextLog": 1, "Dataframe": 1, "TimeSeries": args.plots}
        check(all(classes[c] >= n for c, n in wanted.items()), f"the viewer shows the blueprint's views ({sum(classes.values())}), not the default layout")
        unhealthy = [(v.name, v.reports) for v in state.views if v.reports]
        check(not unhealthy, f"every view visualizes without errors {unhealthy or ''}")
        if recording:
            screenshot(viewer, recording, args.out)
    finally:
        viewer.close()
    if Path(args.out).exists():
        size, stddev, lit = image_stats(args.out)
        check(stddev > 8 and 0.005 < lit < 0.9, f"screenshot {args.out} {size[0]}x{size[1]} is not blank (σ {stddev:.1f}, {lit:.1%} lit)")
    else:
        check(False, f"screenshot {args.out} written")

    if args.default_png:
        viewer = Viewer(args, None, args.mode, rrd)
        try:
            state, recording = viewer.wait_loaded(end_ns, args.timeout)
            print(f"     without the blueprint: {[(v.view_class, v.name) for v in state.views]}")
            if recording:
                screenshot(viewer, recording, args.default_png)
        finally:
            viewer.close()


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("mcap")
    parser.add_argument("rbl")
    parser.add_argument("out", help="screenshot (PNG)")
    parser.add_argument("--default-png", help="also a screenshot without the blueprint")
    parser.add_argument("--mode", choices=["stdin", "args", "convert"], default="stdin",
                        help="stdin: `rerun NAME.mcap - < NAME.rbl` (applied); args: `rerun NAME.mcap NAME.rbl` "
                             "(not applied by Rerun 0.41); convert: the .mcap converted to .rrd with the same "
                             "application id, both opened through the viewer catalog (applied)")
    parser.add_argument("--application-id", help="expected application id (default: the viewer's for the .mcap)")
    parser.add_argument("--plots", type=int, default=4, help="expected number of time series views")
    parser.add_argument("--timeline", default="message_log_time")
    parser.add_argument("--window-size", default="1600x1000")
    parser.add_argument("--timeout", type=float, default=60.0, help="seconds to wait for the recording to load")
    parser.add_argument("--rerun", default=os.environ.get("RERUN", "rerun"), help="the rerun CLI (default: $RERUN or rerun)")
    parser.add_argument("--no-viewer", action="store_true", help="only check the file and rerun rrd verify/print")
    args = parser.parse_args()
    bindir = str(Path(args.rerun).parent) if os.sep in args.rerun else None
    if bindir:  # the SDK's ViewerClient finds the viewer through PATH too
        os.environ["PATH"] = bindir + os.pathsep + os.environ.get("PATH", "")

    expected_app = check_file(args)
    check_rerun_cli(args)
    if not args.no_viewer:
        check_viewer(args, expected_app)
    if FAILURES:
        print(f"{len(FAILURES)} check(s) failed", file=sys.stderr)
        sys.exit(1)
    print("all checks passed")


if __name__ == "__main__":
    main()
