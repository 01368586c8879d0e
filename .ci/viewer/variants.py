"""Write the blueprints the viewer check opens, one per screenshot, and the plan naming them.

`python variants.py RRD WORKDIR` writes into WORKDIR:
* `recording.rrd`: the recording store of RRD without its blueprint, so the only blueprint
  the viewer gets is the one of the shot;
* `tab-NN.rbl`: the recording's own blueprint with one tab made active in its tab container
  (the other containers on their default tab), the time panel on the timeline that tab's
  view is meant for, the side panels collapsed and the time panel down to its bar;
* `open.rbl` (first): the recording's own blueprint as it opens (its time panel untouched:
  the replay to the first solution, held there), the side panels collapsed;
* `view-NN.rbl`: the same blueprint with one view maximized (it fills the viewport), its
  legend hidden (a legend alone is not data), every panel collapsed;
* `plan.json`: the shots in order, with the view, its class and its timeline.

Each variant is the stored blueprint (every chunk, at blueprint time 0) plus a few overrides
at blueprint time 1, so every other setting of the real blueprint is kept.
"""

from __future__ import annotations

import json
import re
import sys
from pathlib import Path

import rerun.blueprint as rrb
import rerun.experimental as rrx
import rerun_bindings as bindings
from rerun.recording_stream import RecordingStream

import layout as lay


def slug(text: str) -> str:
    return re.sub(r"[^a-z0-9]+", "-", text.lower()).strip("-")[:48] or "view"


def write_variant(reader: rrx.RrdReader, store, path: Path, overrides) -> None:
    """The stored blueprint of `store`, then `overrides(stream)` at blueprint time 1."""
    stream = lay.blueprint_stream(reader, store)
    stream.set_time("blueprint", sequence=1)
    overrides(stream)
    bindings.save_blueprint(str(path), stream.to_native())


def collapse(stream: RecordingStream) -> None:
    """Side panels closed and the time panel down to its one bar (which names the timeline)."""
    stream.log("blueprint_panel", rrb.archetypes.PanelBlueprint(state="collapsed"))
    stream.log("selection_panel", rrb.archetypes.PanelBlueprint(state="collapsed"))
    stream.log("time_panel", rrb.archetypes.TimePanelBlueprint.from_fields(state="collapsed"))


def set_timeline(stream: RecordingStream, timeline: str | None) -> None:
    """The time panel on `timeline`, following its end (the whole tree, every sample), with
    the recording's opening loop turned off, so the picture does not depend on how long the
    page took to load."""
    if timeline is not None:
        stream.log("time_panel", rrb.archetypes.TimePanelBlueprint.from_fields(timeline=timeline))
    stream.log(
        "time_panel",
        rrb.archetypes.TimePanelBlueprint.from_fields(play_state="following", loop_mode="off"),
    )


def main(rrd: str, workdir: str) -> int:
    out = Path(workdir)
    out.mkdir(parents=True, exist_ok=True)
    try:
        layout = lay.read_layout(rrd)
        timelines = lay.entity_timelines(rrd)
    except (lay.LayoutError, OSError, ValueError) as error:
        print(f"viewer check: {error}", file=sys.stderr)
        return 2
    reader = rrx.RrdReader(rrd)
    recording = reader.recordings()[0]
    blueprint = reader.blueprints()[0]
    reader.stream(store=recording).write_rrd(
        out / "recording.rrd",
        application_id=recording.application_id,
        recording_id=recording.recording_id,
    )

    timeline_of = {
        v.path: lay.view_timeline(v, timelines, layout.default_timeline) for v in layout.views_in_order()
    }
    shots = []

    def add(kind: str, view: lay.View, overrides, **extra) -> None:
        number = len(shots) + 1
        name = f"{number:02d}-{kind}-{slug(view.name)}"
        write_variant(reader, blueprint, out / f"{name}.rbl", overrides)
        shots.append(
            {
                "name": name,
                "kind": kind,
                "view": view.name,
                "view_class": view.view_class,
                "view_path": view.path,
                "timeline": timeline_of[view.path],
                "entities": len(lay.matched_entities(view, sorted(timelines))),
                **extra,
            }
        )

    # The layout as it opens, its time panel as the recording sets it.
    views = layout.views_in_order()
    if views:
        add("open", views[0], collapse)

    # One screenshot of the whole layout per tab of every tab container.
    for container in layout.tab_containers():
        for child in container.children:
            view = layout.views.get(child)
            if view is None:  # a container as a tab: show it, named after its first view
                nested = [v for v in layout.views_in_order() if v.path in _descendants(layout, child)]
                if not nested:
                    continue
                view = nested[0]

            def tab_overrides(stream, container=container, child=child, view=view):
                stream.log(
                    container.path.lstrip("/"),
                    rrb.archetypes.ContainerBlueprint.from_fields(active_tab=child),
                )
                set_timeline(stream, timeline_of[view.path])
                collapse(stream)

            add("tab", view, tab_overrides, tab_of=container.path)

    if all(s["kind"] == "open" for s in shots):  # a layout without tabs
        if views:

            def layout_overrides(stream):
                set_timeline(stream, layout.default_timeline)
                collapse(stream)

            add("tab", views[0], layout_overrides)

    # One screenshot per view, maximized, for the pixel check.
    for view in layout.views_in_order():

        def view_overrides(stream, view=view):
            stream.log("viewport", rrb.archetypes.ViewportBlueprint.from_fields(maximized=view.uuid.bytes))
            if view.view_class == "TimeSeries":
                stream.log(f"{view.path.lstrip('/')}/PlotLegend", rrb.archetypes.PlotLegend(visible=False))
            set_timeline(stream, timeline_of[view.path])
            collapse(stream)

        add("view", view, view_overrides)

    plan = {"application_id": layout.application_id, "recording": "recording.rrd", "shots": shots}
    (out / "plan.json").write_text(json.dumps(plan, indent=2) + "\n")
    print(f"viewer check: {len(shots)} shots planned (the layout as it opens, "
          f"{sum(s['kind'] == 'tab' for s in shots)} tabs, "
          f"{sum(s['kind'] == 'view' for s in shots)} views)")
    return 0


def _descendants(layout: lay.Layout, path: str) -> set[str]:
    found = {path}
    for child in layout.containers.get(path, lay.Container(path, "", [])).children:
        found |= _descendants(layout, child)
    return found


if __name__ == "__main__":
    if len(sys.argv) != 3:
        print("usage: variants.py RRD WORKDIR", file=sys.stderr)
        sys.exit(2)
    sys.exit(main(sys.argv[1], sys.argv[2]))
