//! Reading an `.rrd` back, row by row, with the viewer's latest-at rule, so tests can check
//! what a person would see (feature `readback`).
//!
//! Decodes the whole file into memory: meant for the recordings of tests and reports (a few
//! MB), not for long captures.

use std::collections::{BTreeMap, BTreeSet};
use std::fs::File;
use std::io::BufReader;
use std::path::Path;

use re_log_encoding::DecoderApp;
use re_sdk_types::blueprint::archetypes::TimeAxis;
use rerun::blueprint::components::{
    AbsoluteTimeRange, LoopMode, PlayState, PlaybackSpeed, QueryExpression, TimelineName,
    ViewClass, ViewOrigin,
};
use rerun::components::{
    DrawOrder, LineStrip2D, MarkerShape, Name, Position2D, Scalar, Scale3D, Text,
};
use rerun::log::{Chunk, LogMsg};
use rerun::{LineStrips2D, Points2D, Scalars, SeriesPoints, StoreKind, TextDocument, Transform3D};

use crate::error::VizError;

/// One logged row of the recording store, with the components this crate logs.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    /// Entity path, e.g. `/phase/best/paper`.
    pub entity: String,
    /// Whether the row is static (visible on every timeline).
    pub is_static: bool,
    /// Timeline name -> raw time (sequence number, or nanoseconds for `time`).
    pub times: BTreeMap<String, i64>,
    /// Line strips (`LineStrips2D`).
    pub strips: Vec<Vec<[f32; 2]>>,
    /// Line-strip labels.
    pub strip_labels: Vec<String>,
    /// Points (`Points2D`).
    pub points: Vec<[f32; 2]>,
    /// Point labels.
    pub point_labels: Vec<String>,
    /// Scalars (`Scalars`).
    pub scalars: Vec<f64>,
    /// Scale of a `Transform3D`.
    pub scale: Option<[f32; 3]>,
    /// Text of a `TextDocument`.
    pub text: Option<String>,
    /// Whether the row carries a `SeriesPoints` style (marker shapes).
    pub series_points: bool,
    /// Draw order of a `LineStrips2D`.
    pub draw_order: Option<f32>,
    /// Colours of a `LineStrips2D` (RGBA), one per strip or one for all.
    pub strip_colors: Vec<[u8; 4]>,
    /// Draw order of a `Points2D`.
    pub point_draw_order: Option<f32>,
    /// A `Clear` row: `Some(recursive)`.
    pub clear: Option<bool>,
}

/// Everything in a file.
#[derive(Debug, Default)]
pub struct Rrd {
    /// Rows of the recording store (not the blueprint), in file order.
    pub rows: Vec<Row>,
    /// Entity paths written to the blueprint store.
    pub blueprint_entities: BTreeSet<String>,
    /// The blueprint's views: display name -> contents (query expressions, e.g. `+ /phase/**`).
    pub views: BTreeMap<String, Vec<String>>,
    /// The blueprint's views with their class and origin: display name -> view.
    pub view_layout: BTreeMap<String, View>,
    /// Distinct recording stores announced.
    pub recordings: usize,
    /// Distinct blueprint stores announced.
    pub blueprints: usize,
    /// Whether a blueprint was marked for activation.
    pub blueprint_activated: bool,
    /// RRD footers (manifests) found: a complete file ends with one per store.
    pub footer_manifests: usize,
    /// The time panel of the blueprint, if it sets one.
    pub time_panel: TimePanel,
}

/// What the blueprint's time panel sets (`None`: left to the viewer).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct TimePanel {
    /// The active timeline.
    pub timeline: Option<String>,
    /// Whether playback starts paused.
    pub paused: Option<bool>,
    /// The time selection, inclusive, in raw times of the timeline.
    pub selection: Option<(i64, i64)>,
    /// Whether playback loops within the time selection.
    pub loops_selection: Option<bool>,
    /// The playback speed.
    pub speed: Option<f64>,
}

/// One end of a time-series view's x-axis range (`TimeAxis` view range).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AxisEnd {
    /// The end of the timeline (unbounded).
    Infinite,
    /// A raw time of the timeline.
    Absolute(i64),
    /// An offset from the time cursor.
    CursorRelative(i64),
}

/// One view of the blueprint, as the viewer reads it.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct View {
    /// View class, e.g. `2D`, `TimeSeries`, `TextDocument`.
    pub class: String,
    /// Space origin, e.g. `/` or `/gap` (what `$origin` in the contents stands for).
    pub origin: String,
    /// Contents: query expressions, e.g. `+ $origin/**` or `- /controls_plane/qp`.
    pub contents: Vec<String>,
    /// The x-axis range its blueprint sets (`None`: the viewer's default, which for a
    /// sequence of more than 2000 steps is the cursor ± 1000).
    pub time_axis: Option<(AxisEnd, AxisEnd)>,
}

impl View {
    /// The contents' rules with `$origin` substituted: `(include, path, recursive)`.
    fn rules(&self) -> Vec<(bool, String, bool)> {
        let origin = self.origin.trim_end_matches('/');
        self.contents
            .iter()
            .filter_map(|q| {
                let q = q.trim();
                let (include, rest) = match q.split_at_checked(1) {
                    Some(("+", rest)) => (true, rest.trim()),
                    Some(("-", rest)) => (false, rest.trim()),
                    _ => (true, q),
                };
                if rest.is_empty() {
                    return None;
                }
                let rest = rest.replace("$origin", origin);
                let (path, recursive) = match rest.strip_suffix("/**") {
                    Some(p) => (p.to_owned(), true),
                    None if rest == "**" => (String::new(), true),
                    None => (rest, false),
                };
                let path = format!("/{}", path.trim_matches('/'));
                Some((include, path, recursive))
            })
            .collect()
    }

    /// Whether the view's entity filter takes `entity` (e.g. `/gap/paper`), with Rerun's rule
    /// that the most specific matching rule decides: a longer path over a shorter one, an
    /// exact rule over a recursive one on the same path, an exclusion over an inclusion.
    pub fn matches(&self, entity: &str) -> bool {
        let entity = format!("/{}", entity.trim_matches('/'));
        self.rules()
            .into_iter()
            .filter(|(_, path, recursive)| {
                entity == *path
                    || (*recursive && (path == "/" || entity.starts_with(&format!("{path}/"))))
            })
            .max_by_key(|(include, path, recursive)| {
                let depth = if path == "/" {
                    0
                } else {
                    path.matches('/').count()
                };
                (depth, !recursive, !include)
            })
            .is_some_and(|(include, _, _)| include)
    }

    /// Whether the contents name `entity` in an exclusion (it is hidden on purpose).
    pub fn excludes_by_name(&self, entity: &str) -> bool {
        self.rules()
            .iter()
            .any(|(include, path, recursive)| !include && !recursive && path == entity)
    }
}

/// Decodes the `.rrd` file at `path`.
pub fn read(path: &Path) -> Result<Rrd, VizError> {
    let error = |message: String| VizError::Read {
        path: path.to_owned(),
        message,
    };
    let file = File::open(path).map_err(|e| error(e.to_string()))?;
    let mut rrd = Rrd::default();
    let mut store_ids = BTreeSet::new();
    let mut view_names: BTreeMap<String, String> = BTreeMap::new();
    let mut view_classes: BTreeMap<String, String> = BTreeMap::new();
    let mut view_origins: BTreeMap<String, String> = BTreeMap::new();
    let mut view_contents: BTreeMap<String, Vec<String>> = BTreeMap::new();
    let mut view_axes: BTreeMap<String, (AxisEnd, AxisEnd)> = BTreeMap::new();
    let mut messages = DecoderApp::decode_lazy(BufReader::new(file));
    for msg in messages.by_ref() {
        match msg.map_err(|e| error(e.to_string()))? {
            LogMsg::SetStoreInfo(info) => {
                let id = info.info.store_id;
                let is_blueprint = id.kind() == StoreKind::Blueprint;
                if store_ids.insert(id) {
                    if is_blueprint {
                        rrd.blueprints += 1;
                    } else {
                        rrd.recordings += 1;
                    }
                }
            }
            LogMsg::BlueprintActivationCommand(cmd) => rrd.blueprint_activated |= cmd.make_active,
            LogMsg::ArrowMsg(store, arrow) => {
                let chunk = Chunk::from_arrow_msg(&arrow)?;
                if store.kind() == StoreKind::Blueprint {
                    let entity = chunk.entity_path().to_string();
                    let names = column(&chunk, "ViewBlueprint:display_name", |n: &Name| {
                        n.0.as_str().to_owned()
                    });
                    if let Some(name) = names.into_iter().flatten().last() {
                        view_names.insert(entity.clone(), name);
                    }
                    let classes =
                        column(&chunk, "ViewBlueprint:class_identifier", |c: &ViewClass| {
                            c.0.as_str().to_owned()
                        });
                    if let Some(class) = classes.into_iter().flatten().last() {
                        view_classes.insert(entity.clone(), class);
                    }
                    let origins = column(&chunk, "ViewBlueprint:space_origin", |o: &ViewOrigin| {
                        o.0.as_str().to_owned()
                    });
                    if let Some(origin) = origins.into_iter().flatten().last() {
                        view_origins.insert(entity.clone(), origin);
                    }
                    let queries = column(&chunk, "ViewContents:query", |q: &QueryExpression| {
                        q.0.as_str().to_owned()
                    });
                    if let Some(row) = queries.into_iter().rfind(|q| !q.is_empty()) {
                        view_contents.insert(entity.clone(), row);
                    }
                    let axes = column(
                        &chunk,
                        TimeAxis::descriptor_view_range().component,
                        |r: &re_sdk_types::blueprint::components::TimeRange| {
                            (axis_end(&r.0.start), axis_end(&r.0.end))
                        },
                    );
                    if let Some(range) = axes.into_iter().flatten().last() {
                        view_axes.insert(entity.clone(), range);
                    }
                    read_time_panel(&chunk, &mut rrd.time_panel);
                    rrd.blueprint_entities.insert(entity);
                } else {
                    rrd.rows.extend(rows_of(&chunk));
                }
            }
        }
    }
    rrd.view_layout = view_names
        .into_iter()
        .map(|(entity, name)| {
            let contents = view_contents.remove(&format!("{entity}/ViewContents"));
            let view = View {
                class: view_classes.remove(&entity).unwrap_or_default(),
                origin: view_origins
                    .remove(&entity)
                    .unwrap_or_else(|| "/".to_owned()),
                contents: contents.unwrap_or_default(),
                time_axis: view_axes.remove(&format!("{entity}/TimeAxis")),
            };
            (name, view)
        })
        .collect();
    rrd.views = rrd
        .view_layout
        .iter()
        .map(|(name, view)| (name.clone(), view.contents.clone()))
        .collect();
    rrd.footer_manifests = messages
        .rrd_manifests()
        .map_err(|e| error(format!("footer: {e}")))?
        .len();
    Ok(rrd)
}

/// The time-panel components of a blueprint chunk, if it has any (the last write wins).
fn read_time_panel(chunk: &Chunk, panel: &mut TimePanel) {
    let timeline = column(chunk, "TimePanelBlueprint:timeline", |t: &TimelineName| {
        t.0.as_str().to_owned()
    });
    if let Some(t) = timeline.into_iter().flatten().last() {
        panel.timeline = Some(t);
    }
    let play = column(chunk, "TimePanelBlueprint:play_state", |p: &PlayState| {
        *p == PlayState::Paused
    });
    if let Some(p) = play.into_iter().flatten().last() {
        panel.paused = Some(p);
    }
    let selection = column(
        chunk,
        "TimePanelBlueprint:time_selection",
        |r: &AbsoluteTimeRange| (r.0.min.0, r.0.max.0),
    );
    if let Some(s) = selection.into_iter().flatten().last() {
        panel.selection = Some(s);
    }
    let loops = column(chunk, "TimePanelBlueprint:loop_mode", |m: &LoopMode| {
        *m == LoopMode::Selection
    });
    if let Some(l) = loops.into_iter().flatten().last() {
        panel.loops_selection = Some(l);
    }
    let speed = column(
        chunk,
        "TimePanelBlueprint:playback_speed",
        |s: &PlaybackSpeed| s.0.0,
    );
    if let Some(v) = speed.into_iter().flatten().last() {
        panel.speed = Some(v);
    }
}

fn axis_end(end: &rerun::datatypes::TimeRangeBoundary) -> AxisEnd {
    use rerun::datatypes::TimeRangeBoundary as B;
    match end {
        B::Infinite => AxisEnd::Infinite,
        B::Absolute(t) => AxisEnd::Absolute(t.0),
        B::CursorRelative(t) => AxisEnd::CursorRelative(t.0),
    }
}

/// Row `i` of a [`column`] (empty if the component is absent).
fn nth<T: Clone>(column: &[Vec<T>], i: usize) -> Vec<T> {
    column.get(i).cloned().unwrap_or_default()
}

/// Per-row values of component `C` of `chunk` (empty rows where it is absent).
fn column<C: rerun::Component, T>(
    chunk: &Chunk,
    component: impl Into<rerun::ComponentIdentifier>,
    f: impl Fn(&C) -> T,
) -> Vec<Vec<T>> {
    chunk
        .iter_component::<C>(component.into())
        .map(|row| row.iter().map(&f).collect())
        .collect()
}

fn rows_of(chunk: &Chunk) -> Vec<Row> {
    let strips = column(
        chunk,
        LineStrips2D::descriptor_strips().component,
        |s: &LineStrip2D| s.0.iter().map(|v| v.0).collect::<Vec<_>>(),
    );
    let strip_labels = column(
        chunk,
        LineStrips2D::descriptor_labels().component,
        |t: &Text| t.as_str().to_owned(),
    );
    let points = column(
        chunk,
        Points2D::descriptor_positions().component,
        |p: &Position2D| p.0.0,
    );
    let point_labels = column(
        chunk,
        Points2D::descriptor_labels().component,
        |t: &Text| t.as_str().to_owned(),
    );
    let scalars = column(
        chunk,
        Scalars::descriptor_scalars().component,
        |s: &Scalar| s.0.0,
    );
    let scales = column(
        chunk,
        Transform3D::descriptor_scale().component,
        |s: &Scale3D| s.0.0,
    );
    let texts = column(
        chunk,
        TextDocument::descriptor_text().component,
        |t: &Text| t.as_str().to_owned(),
    );
    let draw_orders = column(
        chunk,
        LineStrips2D::descriptor_draw_order().component,
        |d: &DrawOrder| d.0.0,
    );
    let strip_colors = column(
        chunk,
        LineStrips2D::descriptor_colors().component,
        |c: &rerun::components::Color| c.to_array(),
    );
    let point_draw_orders = column(
        chunk,
        Points2D::descriptor_draw_order().component,
        |d: &DrawOrder| d.0.0,
    );
    let markers = column(
        chunk,
        SeriesPoints::descriptor_markers().component,
        |_: &MarkerShape| (),
    );
    let clears = column(
        chunk,
        rerun::Clear::descriptor_is_recursive().component,
        |c: &rerun::components::ClearIsRecursive| c.0.0,
    );
    let times: Vec<(String, &[i64])> = chunk
        .timelines()
        .iter()
        .map(|(name, col)| (name.to_string(), col.times_raw()))
        .collect();
    (0..chunk.num_rows())
        .map(|i| Row {
            entity: chunk.entity_path().to_string(),
            is_static: chunk.is_static(),
            times: times
                .iter()
                .filter_map(|(name, t)| Some((name.clone(), *t.get(i)?)))
                .collect(),
            strips: nth(&strips, i),
            strip_labels: nth(&strip_labels, i),
            points: nth(&points, i),
            point_labels: nth(&point_labels, i),
            scalars: nth(&scalars, i),
            scale: scales.get(i).and_then(|s| s.first().copied()),
            text: texts.get(i).and_then(|t| t.first().cloned()),
            series_points: markers.get(i).is_some_and(|m| !m.is_empty()),
            draw_order: draw_orders.get(i).and_then(|d| d.first().copied()),
            strip_colors: nth(&strip_colors, i),
            point_draw_order: point_draw_orders.get(i).and_then(|d| d.first().copied()),
            clear: clears.get(i).and_then(|c| c.first().copied()),
        })
        .collect()
}

impl Rrd {
    /// All entity paths of the recording.
    pub fn entities(&self) -> BTreeSet<String> {
        self.rows.iter().map(|r| r.entity.clone()).collect()
    }

    /// Entity paths strictly below `prefix` (e.g. `/control` gives `/control/qp`, ...).
    pub fn entities_under(&self, prefix: &str) -> BTreeSet<String> {
        let below = format!("{}/", prefix.trim_end_matches('/'));
        self.rows
            .iter()
            .filter(|r| r.entity.starts_with(&below))
            .map(|r| r.entity.clone())
            .collect()
    }

    /// Rows of `entity`.
    pub fn rows_of<'a: 'e, 'e>(&'a self, entity: &'e str) -> impl Iterator<Item = &'a Row> + 'e {
        self.rows.iter().filter(move |r| r.entity == entity)
    }

    /// The last static row of `entity` with a value `has` (the viewer shows the last write).
    pub fn last_static(&self, entity: &str, has: impl Fn(&Row) -> bool) -> Option<&Row> {
        self.rows
            .iter()
            .rfind(|r| r.entity == entity && r.is_static && has(r))
    }

    /// `(time, first scalar)` of the temporal rows of `entity` on `timeline`, sorted by time.
    pub fn scalar_series(&self, entity: &str, timeline: &str) -> Vec<(i64, f64)> {
        let mut series: Vec<(i64, f64)> = self
            .rows_of(entity)
            .filter_map(|r| Some((*r.times.get(timeline)?, *r.scalars.first()?)))
            .collect();
        series.sort_by_key(|(t, _)| *t);
        series
    }

    /// Timelines any row of the recording is on.
    pub fn timelines(&self) -> BTreeSet<String> {
        self.rows
            .iter()
            .flat_map(|r| r.times.keys().cloned())
            .collect()
    }

    /// The largest time of any row on `timeline`.
    pub fn last_time(&self, timeline: &str) -> Option<i64> {
        self.rows
            .iter()
            .filter_map(|r| r.times.get(timeline).copied())
            .max()
    }

    /// The viewer's latest-at: for `prefix` and each entity under it, its static row, else its
    /// latest row on `timeline` at or before `t` that has line strips; the strips visible.
    pub fn strips_at(&self, prefix: &str, timeline: &str, t: i64) -> Vec<Vec<[f32; 2]>> {
        self.latest_at(prefix, timeline, t)
            .into_iter()
            .flat_map(|r| r.strips.clone())
            .collect()
    }

    /// The segments (consecutive point pairs) of [`Self::strips_at`]: a tree's edges, however
    /// they are joined into strips.
    pub fn segments_at(&self, prefix: &str, timeline: &str, t: i64) -> Vec<[[f32; 2]; 2]> {
        self.latest_at(prefix, timeline, t)
            .into_iter()
            .flat_map(|r| r.strips.iter())
            .flat_map(|s| s.windows(2).map(|w| [w[0], w[1]]))
            .collect()
    }

    /// The number of segments [`Self::segments_at`] would return, without copying them.
    pub fn segment_count_at(&self, prefix: &str, timeline: &str, t: i64) -> usize {
        self.latest_at(prefix, timeline, t)
            .into_iter()
            .flat_map(|r| r.strips.iter())
            .map(|s| s.len().saturating_sub(1))
            .sum()
    }

    /// The viewer's latest-at of the points of `entity` on `timeline` at `t`: its static row
    /// with points, else its latest temporal row with points at or before `t` (empty if none).
    pub fn points_at(&self, entity: &str, timeline: &str, t: i64) -> Vec<[f32; 2]> {
        let rows = || self.rows_of(entity).filter(|r| !r.points.is_empty());
        if let Some(r) = rows().filter(|r| r.is_static).last() {
            return r.points.clone();
        }
        rows()
            .filter_map(|r| Some((*r.times.get(timeline)?, r)))
            .filter(|(time, _)| *time <= t)
            .max_by_key(|(time, _)| *time)
            .map(|(_, r)| r.points.clone())
            .unwrap_or_default()
    }

    /// The number of strips [`Self::strips_at`] would return, without copying them.
    pub fn strip_count_at(&self, prefix: &str, timeline: &str, t: i64) -> usize {
        self.latest_at(prefix, timeline, t)
            .into_iter()
            .map(|r| r.strips.len())
            .sum()
    }

    fn latest_at(&self, prefix: &str, timeline: &str, t: i64) -> Vec<&Row> {
        let mut latest: BTreeMap<&str, (i64, usize, &Row)> = BTreeMap::new();
        let below = format!("{prefix}/");
        // Clears at or before `t` on `timeline`: (entity, time, file position, recursive).
        let clears: Vec<(&str, i64, usize, bool)> = self
            .rows
            .iter()
            .enumerate()
            .filter_map(|(k, r)| {
                let recursive = r.clear?;
                let time = *r.times.get(timeline)?;
                (time <= t).then_some((r.entity.as_str(), time, k, recursive))
            })
            .collect();
        for (k, row) in self.rows.iter().enumerate().filter(|(_, r)| {
            (r.entity == prefix || r.entity.starts_with(&below)) && !r.strips.is_empty()
        }) {
            // Static rows win over temporal ones; among equals, the later write wins.
            let time = if row.is_static {
                i64::MIN
            } else {
                match row.times.get(timeline) {
                    Some(&time) if time <= t => time,
                    _ => continue,
                }
            };
            let entry = latest.entry(row.entity.as_str()).or_insert((time, k, row));
            let replace = match (entry.2.is_static, row.is_static) {
                (true, false) => false,
                (false, true) => true,
                _ => time >= entry.0,
            };
            if replace {
                *entry = (time, k, row);
            }
        }
        // A temporal row is hidden by a later clear of its entity, or of an ancestor when the
        // clear is recursive (the viewer's rule: the later (time, write) wins).
        latest.retain(|entity, (time, k, row)| {
            row.is_static
                || !clears.iter().any(|&(cleared, at, ck, recursive)| {
                    let covers = *entity == cleared
                        || (recursive
                            && entity.starts_with(cleared)
                            && entity[cleared.len()..].starts_with('/'));
                    covers && (at, ck) > (*time, *k)
                })
        });
        latest.into_values().map(|(_, _, r)| r).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn view(origin: &str, contents: &[&str]) -> View {
        View {
            class: "TimeSeries".into(),
            origin: origin.into(),
            contents: contents.iter().map(|q| q.to_string()).collect(),
            time_axis: None,
        }
    }

    #[test]
    fn filter_follows_the_most_specific_rule() {
        let v = view("/anytime/cost", &["+ $origin/**"]);
        assert!(v.matches("/anytime/cost"));
        assert!(v.matches("/anytime/cost/e/paper/median"));
        assert!(!v.matches("/anytime/cost_time/e/paper/median"));
        let v = view("/", &["+ /controls_plane/**", "- /controls_plane/qp"]);
        assert!(v.matches("/controls_plane/paper"));
        assert!(!v.matches("/controls_plane/qp"));
        assert!(v.matches("/controls_plane/qp/u0"));
        assert!(v.excludes_by_name("/controls_plane/qp"));
        assert!(!v.matches("/phase/best/paper"));
        let v = view("/", &["+ /**", "- /phase/**", "+ /phase/best/**"]);
        assert!(v.matches("/summary"));
        assert!(!v.matches("/phase/tree/paper"));
        assert!(v.matches("/phase/best/paper"));
    }
}
