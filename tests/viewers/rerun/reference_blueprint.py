#!/usr/bin/env python3
"""The layout skyfleet writes itself (src/record/blueprint.rs), made with the Rerun 0.41 Python SDK.

Not used at run time: it is the reference the Rust encoder was modelled on (chunk schemas,
component names and types, entity paths) and a way to compare the two files chunk by chunk,
e.g. `rerun rrd print -vv` of both. Usage:

    reference_blueprint.py APPLICATION_ID OUT.rbl [--watch 0,1,2] [--fields altitude_m,airspeed_mps,…]

The application id must be the recording's: for `rerun NAME.mcap` it is NAME (dots as `_`).
"""

import argparse

import rerun as rr
import rerun.blueprint as rrb
from rerun.blueprint.encodings import ComponentSourceKind, VisualizerComponentMapping

STATE = "skyfleet.AircraftState:message"
# The watch-list colours of the map's fixes (src/record/writer.rs, Okabe–Ito).
PALETTE = [(230, 159, 0), (86, 180, 233), (0, 158, 115), (240, 228, 66),
           (0, 114, 178), (213, 94, 0), (204, 121, 167), (153, 153, 153)]
TITLES = {"altitude_m": "altitude h (m)", "airspeed_mps": "airspeed V (m/s)",
          "alpha_deg": "angle of attack α (deg)", "thrust_n": "thrust T (N)"}


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("application_id")
    parser.add_argument("out")
    parser.add_argument("--watch", default=",".join(str(i) for i in range(16)))
    parser.add_argument("--fields", default="altitude_m,airspeed_mps,alpha_deg,thrust_n")
    parser.add_argument("--zoom", type=float, default=13.0)
    parser.add_argument("--max-aircraft", type=int, default=16)
    args = parser.parse_args()
    ids = [int(i) for i in args.watch.split(",") if i][: args.max_aircraft]

    def line(field, slot, aircraft):
        mapping = VisualizerComponentMapping(target="Scalars:scalars", source_kind=ComponentSourceKind.SourceComponent,
                                             source_component=STATE, selector=f".{field}")
        return rr.SeriesLines(names=f"{aircraft:04d}", colors=[PALETTE[slot % len(PALETTE)]]).visualizer(mappings=[mapping])

    def plot(field):
        paths = [f"/aircraft/{i:04d}/state" for i in ids]
        return rrb.TimeSeriesView(origin="/aircraft", contents=paths, name=TITLES.get(field, field),
                                  plot_legend=rrb.PlotLegend(visible=False),
                                  overrides={p: line(field, slot, i) for slot, (i, p) in enumerate(zip(ids, paths))})

    # /fleet/poses is InstancePoses3D: a box override is drawn once per pose (x forward).
    fleet = {"/fleet/poses": rr.Boxes3D(half_sizes=[[60.0, 40.0, 8.0]], colors=[(200, 200, 200)]).visualizer()}
    fleet.update({f"/aircraft/{i:04d}/transform": rr.TransformAxes3D(axis_length=100.0).visualizer() for i in ids})
    blueprint = rrb.Blueprint(
        rrb.Horizontal(
            rrb.Vertical(
                rrb.Horizontal(rrb.MapView(origin="/", name="map", zoom=args.zoom),
                               rrb.Spatial3DView(origin="/", name="fleet (enu)", overrides=fleet)),
                rrb.Horizontal(rrb.TextLogView(origin="/log", name="log"),
                               rrb.DataframeView(origin="/events", name="events")),
                row_shares=[3, 1]),
            rrb.Vertical(*[plot(field) for field in args.fields.split(",")]),
            column_shares=[3, 2]),
        rrb.BlueprintPanel(state="collapsed"),
        rrb.SelectionPanel(state="collapsed"),
        rrb.TimePanel(timeline="message_log_time"),
    )
    blueprint.save(args.application_id, args.out)


if __name__ == "__main__":
    main()
