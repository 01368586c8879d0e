//! Reading an `.rrd` back, row by row, with `re_log_encoding`'s decoder, and the viewer's
//! latest-at rule, so tests check what a person would see.

#![allow(dead_code)] // Each test binary uses a different part.

use std::collections::{BTreeMap, BTreeSet};
use std::fs::File;
use std::io::BufReader;
use std::path::{Path, PathBuf};

use re_log_encoding::DecoderApp;
use viz::rerun::components::{LineStrip2D, Position2D, Scalar};
use viz::rerun::log::{Chunk, LogMsg};
use viz::rerun::{LineStrips2D, Points2D, Scalars, StoreKind};

/// One logged row.
#[derive(Debug, Clone)]
pub struct Row {
    pub entity: String,
    pub is_static: bool,
    /// Timeline name -> raw time (sequence number, or nanoseconds for `time`).
    pub times: BTreeMap<String, i64>,
    pub strips: Vec<Vec<[f32; 2]>>,
    pub points: Vec<[f32; 2]>,
    pub scalars: Vec<f64>,
}

/// Everything in a file.
#[derive(Debug, Default)]
pub struct Rrd {
    /// Rows of the recording store (not the blueprint).
    pub rows: Vec<Row>,
    /// Entity paths written to the blueprint store.
    pub blueprint_entities: BTreeSet<String>,
    /// Distinct store ids announced, by kind.
    pub recordings: usize,
    pub blueprints: usize,
    store_ids: BTreeSet<(bool, String)>,
    /// Whether the blueprint was marked for activation.
    pub blueprint_activated: bool,
    /// RRD footers (manifests) found: a complete file ends with one per store.
    pub footer_manifests: usize,
}

pub fn read(path: &Path) -> Rrd {
    let file = File::open(path).unwrap_or_else(|e| panic!("open {}: {e}", path.display()));
    let mut rrd = Rrd::default();
    let mut messages = DecoderApp::decode_lazy(BufReader::new(file));
    for msg in messages.by_ref() {
        let msg = msg.unwrap_or_else(|e| panic!("decode {}: {e}", path.display()));
        match msg {
            LogMsg::SetStoreInfo(info) => {
                let id = &info.info.store_id;
                let is_blueprint = id.kind() == StoreKind::Blueprint;
                if rrd.store_ids.insert((is_blueprint, format!("{id:?}"))) {
                    if is_blueprint {
                        rrd.blueprints += 1;
                    } else {
                        rrd.recordings += 1;
                    }
                }
            }
            LogMsg::BlueprintActivationCommand(cmd) => rrd.blueprint_activated |= cmd.make_active,
            LogMsg::ArrowMsg(store, arrow) => {
                let chunk = Chunk::from_arrow_msg(&arrow).expect("chunk");
                if store.kind() == StoreKind::Blueprint {
                    rrd.blueprint_entities
                        .insert(chunk.entity_path().to_string());
                } else {
                    rrd.rows.extend(rows_of(&chunk));
                }
            }
        }
    }
    rrd.footer_manifests = messages.rrd_manifests().expect("footer").len();
    rrd
}

fn rows_of(chunk: &Chunk) -> Vec<Row> {
    let n = chunk.num_rows();
    let strips: Vec<Vec<Vec<[f32; 2]>>> = chunk
        .iter_component::<LineStrip2D>(LineStrips2D::descriptor_strips().component)
        .map(|row| {
            row.iter()
                .map(|s| s.0.iter().map(|v| v.0).collect())
                .collect()
        })
        .collect();
    let points: Vec<Vec<[f32; 2]>> = chunk
        .iter_component::<Position2D>(Points2D::descriptor_positions().component)
        .map(|row| row.iter().map(|p| p.0.0).collect())
        .collect();
    let scalars: Vec<Vec<f64>> = chunk
        .iter_component::<Scalar>(Scalars::descriptor_scalars().component)
        .map(|row| row.iter().map(|s| s.0.0).collect())
        .collect();
    (0..n)
        .map(|i| Row {
            entity: chunk.entity_path().to_string(),
            is_static: chunk.is_static(),
            times: chunk
                .timelines()
                .iter()
                .map(|(name, col)| (name.to_string(), col.times_raw()[i]))
                .collect(),
            strips: strips.get(i).cloned().unwrap_or_default(),
            points: points.get(i).cloned().unwrap_or_default(),
            scalars: scalars.get(i).cloned().unwrap_or_default(),
        })
        .collect()
}

impl Rrd {
    /// All entity paths of the recording.
    pub fn entities(&self) -> BTreeSet<String> {
        self.rows.iter().map(|r| r.entity.clone()).collect()
    }

    /// Rows of `entity`.
    pub fn rows_of<'a>(&'a self, entity: &'a str) -> impl Iterator<Item = &'a Row> + 'a {
        self.rows.iter().filter(move |r| r.entity == entity)
    }

    /// Timelines any row of the recording is on.
    pub fn timelines(&self) -> BTreeSet<String> {
        self.rows
            .iter()
            .flat_map(|r| r.times.keys().cloned())
            .collect()
    }

    /// The viewer's latest-at: for `prefix` and each entity under it, its static row, else its
    /// latest row on `timeline` at or before `t` that has line strips; the strips visible.
    pub fn strips_at(&self, prefix: &str, timeline: &str, t: i64) -> Vec<Vec<[f32; 2]>> {
        self.latest_at(prefix, timeline, t)
            .into_iter()
            .flat_map(|r| r.strips.clone())
            .collect()
    }

    /// The number of strips [`Self::strips_at`] would return, without copying them.
    pub fn strip_count_at(&self, prefix: &str, timeline: &str, t: i64) -> usize {
        self.latest_at(prefix, timeline, t)
            .into_iter()
            .map(|r| r.strips.len())
            .sum()
    }

    fn latest_at(&self, prefix: &str, timeline: &str, t: i64) -> Vec<&Row> {
        let mut latest: BTreeMap<&str, (i64, &Row)> = BTreeMap::new();
        let below = format!("{prefix}/");
        for row in self.rows.iter().filter(|r| {
            (r.entity == prefix || r.entity.starts_with(&below)) && !r.strips.is_empty()
        }) {
            let time = if row.is_static {
                i64::MIN
            } else {
                match row.times.get(timeline) {
                    Some(&time) if time <= t => time,
                    _ => continue,
                }
            };
            let e = latest.entry(row.entity.as_str()).or_insert((time, row));
            if time >= e.0 {
                *e = (time, row);
            }
        }
        latest.into_values().map(|(_, r)| r).collect()
    }
}

/// A fresh, empty directory for one test.
pub fn scratch_dir(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("viz-{name}"));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("scratch dir");
    dir
}

/// Names of the files in `dir`, sorted.
pub fn listing(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .expect("read dir")
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}
