"""The blueprint stored in a recording, read back as a tree of containers and views.

Only the parts the viewer check needs: container kinds and children (for the tabs), view
names, classes, origins and entity filters (for the timeline each view is meant for), the
time panel's timeline, and which timelines each logged entity has data on.
"""

from __future__ import annotations

import dataclasses
import uuid

import rerun.experimental as rrx
import rerun_bindings as bindings
from rerun.recording_stream import RecordingStream

# rerun.blueprint.components.ContainerKind, as stored.
CONTAINER_KINDS = {1: "tabs", 2: "horizontal", 3: "vertical", 4: "grid"}
# Timelines every SDK adds on its own; no view is meant for them.
BOOKKEEPING_TIMELINES = {"log_time", "log_tick"}


class LayoutError(Exception):
    """The recording has no blueprint, or the blueprint is not one this check can read."""


@dataclasses.dataclass
class View:
    path: str  # "/view/<uuid>"
    name: str
    view_class: str  # "2D", "TimeSeries", "TextDocument", ...
    origin: str
    query: list[str]

    @property
    def uuid(self) -> uuid.UUID:
        return uuid.UUID(self.path.rsplit("/", 1)[1])


@dataclasses.dataclass
class Container:
    path: str  # "/container/<uuid>"
    kind: str
    children: list[str]  # entity paths of child containers and views


@dataclasses.dataclass
class Layout:
    application_id: str
    root: str
    containers: dict[str, Container]
    views: dict[str, View]
    default_timeline: str | None

    def tab_containers(self) -> list[Container]:
        """Tab containers in depth-first order from the root (left to right on screen)."""
        found: list[Container] = []

        def walk(path: str) -> None:
            container = self.containers.get(path)
            if container is None:
                return
            if container.kind == "tabs":
                found.append(container)
            for child in container.children:
                walk(child)

        walk(self.root)
        return found

    def views_in_order(self) -> list[View]:
        """Every view reachable from the root, depth first."""
        found: list[View] = []

        def walk(path: str) -> None:
            if path in self.views:
                found.append(self.views[path])
            for child in self.containers.get(path, Container(path, "", [])).children:
                walk(child)

        walk(self.root)
        return found


def _latest(batch, column: str):
    """The last non-null value of `column` in a chunk's record batch, or None."""
    if column not in batch.schema.names:
        return None
    values = [v for v in batch.column(column).to_pylist() if v is not None]
    return values[-1] if values else None


def _one(value):
    """A mono component is stored as a list of one element."""
    if isinstance(value, list):
        return value[0] if value else None
    return value


def read_layout(rrd_path: str) -> Layout:
    """The blueprint of the first blueprint store in `rrd_path`."""
    reader = rrx.RrdReader(rrd_path)
    blueprints = reader.blueprints()
    if not blueprints:
        raise LayoutError(f"{rrd_path}: no blueprint store (the recording was saved without one)")
    store = blueprints[0]
    fields: dict[str, dict[str, object]] = {}
    for chunk in reader.stream(store=store).to_chunks():
        batch = chunk.to_record_batch()
        entry = fields.setdefault(chunk.entity_path, {})
        for column in batch.schema.names:
            if ":" in column:
                value = _latest(batch, column)
                if value is not None:
                    entry[column] = value

    containers: dict[str, Container] = {}
    views: dict[str, View] = {}
    root = None
    default_timeline = None
    for path, entry in fields.items():
        if path.startswith("/container/"):
            kind = CONTAINER_KINDS.get(_one(entry.get("ContainerBlueprint:container_kind")), "unknown")
            children = entry.get("ContainerBlueprint:contents") or []
            # The Rust SDK writes "/view/<id>", the Python SDK "view/<id>".
            containers[path] = Container(path, kind, ["/" + c.lstrip("/") for c in children])
        elif path.startswith("/view/") and path.count("/") == 2:
            query = fields.get(f"{path}/ViewContents", {}).get("ViewContents:query") or ["$origin/**"]
            views[path] = View(
                path=path,
                name=_one(entry.get("ViewBlueprint:display_name")) or path,
                view_class=_one(entry.get("ViewBlueprint:class_identifier")) or "?",
                origin=_one(entry.get("ViewBlueprint:space_origin")) or "/",
                query=list(query),
            )
        elif path == "/viewport":
            raw = _one(entry.get("ViewportBlueprint:root_container"))
            if raw is not None:
                root = f"/container/{uuid.UUID(bytes=bytes(raw))}"
        elif path == "/time_panel":
            default_timeline = _one(entry.get("TimePanelBlueprint:timeline"))
    if root is None or root not in containers:
        raise LayoutError(f"{rrd_path}: the blueprint names no root container (/viewport root_container)")
    return Layout(store.application_id, root, containers, views, default_timeline)


def entity_timelines(rrd_path: str) -> dict[str, set[str]]:
    """Each logged entity of the recording store -> the timelines it has data on
    ("static" for static data), without the bookkeeping timelines."""
    reader = rrx.RrdReader(rrd_path)
    recordings = reader.recordings()
    if not recordings:
        raise LayoutError(f"{rrd_path}: no recording store")
    timelines: dict[str, set[str]] = {}
    for chunk in reader.stream(store=recordings[0]).to_chunks():
        if chunk.is_empty or chunk.entity_path.startswith("/__"):
            continue
        names = {"static"} if chunk.is_static else set(chunk.timeline_names) - BOOKKEEPING_TIMELINES
        timelines.setdefault(chunk.entity_path, set()).update(names)
    return timelines


def _rule_matches(rule: str, entity: str) -> bool:
    if rule.endswith("/**"):
        base = rule[: -len("/**")] or "/"
        return base == "/" or entity == base or entity.startswith(base.rstrip("/") + "/")
    return entity == rule


def matched_entities(view: View, entities: list[str]) -> list[str]:
    """The entities a view's filter includes: some `+` rule matches and no `-` rule does
    (rules as Rerun writes them: `+ /a/**`, `- /a/b`, `$origin` substituted)."""
    include, exclude = [], []
    for raw in view.query:
        rule = raw.strip().replace("$origin", view.origin.rstrip("/") if view.origin != "/" else "")
        if rule.startswith("- "):
            exclude.append(rule[2:].strip())
        else:
            include.append(rule.removeprefix("+ ").strip())
    include = [r if r.startswith("/") else "/" + r for r in include]
    exclude = [r if r.startswith("/") else "/" + r for r in exclude]
    return [
        e
        for e in entities
        if any(_rule_matches(r, e) for r in include) and not any(_rule_matches(r, e) for r in exclude)
    ]


def view_timeline(view: View, timelines: dict[str, set[str]], default: str | None) -> str | None:
    """The timeline a view is meant for: the time panel's own timeline when the view's
    entities have data on it (or only static data); else the timeline most of them have
    data on. None when the view's filter matches no logged entity."""
    matched = matched_entities(view, sorted(timelines))
    if not matched:
        return default
    counts: dict[str, int] = {}
    for entity in matched:
        for name in timelines[entity] - {"static"}:
            counts[name] = counts.get(name, 0) + 1
    if not counts or (default is not None and default in counts):
        return default
    return max(sorted(counts), key=lambda name: counts[name])


def blueprint_stream(reader: rrx.RrdReader, store) -> RecordingStream:
    """A new blueprint stream (of `store`'s application, not made default) holding every
    chunk of the blueprint store `store` of `reader`, to add overrides to or send on."""
    stream = RecordingStream._from_native(
        bindings.new_blueprint(
            application_id=store.application_id,
            make_default=False,
            make_thread_default=False,
            default_enabled=True,
        )
    )
    rrx.send_chunks(reader.stream(store=store), recording=stream)
    return stream
