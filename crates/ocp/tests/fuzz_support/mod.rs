//! The mutator of the fuzz campaigns, shared by the loader's (`fuzz.rs`) and the
//! commands' (the root crate's `tests/fuzz_pipeline.rs`, which includes this file by path):
//! structure-aware mutations of the shipped problem files and text-level damage.
#![allow(dead_code)]

pub mod capped;

use std::path::{Path, PathBuf};

use toml::Value;

/// problems/ of the repository (this file is compiled into tests of the ocp crate and of
/// the root crate).
pub fn problems_dir() -> PathBuf {
    let here = Path::new(env!("CARGO_MANIFEST_DIR"));
    if here.join("problems").is_dir() {
        here.join("problems")
    } else {
        here.join("../../problems")
    }
}

/// The shipped problem files: (file name, text).
pub fn shipped() -> Vec<(String, String)> {
    let mut files: Vec<(String, String)> = std::fs::read_dir(problems_dir())
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .map(|p| {
            (
                p.file_name().unwrap().to_string_lossy().into_owned(),
                std::fs::read_to_string(&p).unwrap(),
            )
        })
        .collect();
    files.sort();
    files
}

/// A path to a value inside a TOML document: table keys and array indices.
#[derive(Debug, Clone)]
pub enum Step {
    Key(String),
    Index(usize),
}

/// Every value's path in `v` (tables and arrays included), depth first.
pub fn paths(v: &Value, prefix: &mut Vec<Step>, out: &mut Vec<Vec<Step>>) {
    match v {
        Value::Table(t) => {
            for (k, x) in t {
                prefix.push(Step::Key(k.clone()));
                out.push(prefix.clone());
                paths(x, prefix, out);
                prefix.pop();
            }
        }
        Value::Array(a) => {
            for (i, x) in a.iter().enumerate() {
                prefix.push(Step::Index(i));
                out.push(prefix.clone());
                paths(x, prefix, out);
                prefix.pop();
            }
        }
        _ => {}
    }
}

/// The value at `path` (reading the document, without the copy a `get_mut` would need).
pub fn get<'a>(v: &'a Value, path: &[Step]) -> Option<&'a Value> {
    path.iter().try_fold(v, |v, s| match (s, v) {
        (Step::Key(k), Value::Table(t)) => t.get(k),
        (Step::Index(i), Value::Array(a)) => a.get(*i),
        _ => None,
    })
}

pub fn get_mut<'a>(v: &'a mut Value, path: &[Step]) -> Option<&'a mut Value> {
    path.iter().try_fold(v, |v, s| match (s, v) {
        (Step::Key(k), Value::Table(t)) => t.get_mut(k),
        (Step::Index(i), Value::Array(a)) => a.get_mut(*i),
        _ => None,
    })
}

/// The values a number (or anything) is replaced by.
pub fn replacement(pick: u64) -> Value {
    let floats = [
        0.0,
        -1.0,
        1e308,
        -1e308,
        1e-300,
        f64::NAN,
        f64::INFINITY,
        f64::NEG_INFINITY,
        4294967295.0,
        1e200,
        -0.0,
        1e-10,
    ];
    let n = floats.len() as u64;
    match pick % (n + 8) {
        i if i < n => Value::Float(floats[i as usize]),
        i if i == n => Value::Integer(i64::MAX),
        i if i == n + 1 => Value::Integer(4294967295),
        i if i == n + 2 => Value::Integer(-1),
        i if i == n + 3 => Value::Integer(0),
        i if i == n + 4 => Value::String("x".into()),
        i if i == n + 5 => Value::Array(vec![]),
        i if i == n + 6 => Value::Array(vec![Value::Float(1.0); 3]),
        _ => Value::Boolean(true),
    }
}

/// One structure-aware mutation of `doc`, chosen by `(kind, a, b)`.
pub fn mutate(doc: &mut Value, kind: u64, a: u64, b: u64) {
    let mut all = Vec::new();
    paths(doc, &mut Vec::new(), &mut all);
    if all.is_empty() {
        return;
    }
    let path = all[(a % all.len() as u64) as usize].clone();
    match kind % 7 {
        // Delete a key or an array entry.
        0 => {
            let (last, parent) = path.split_last().unwrap();
            match (get_mut(doc, parent), last) {
                (Some(Value::Table(t)), Step::Key(k)) => {
                    t.remove(k);
                }
                (Some(Value::Array(v)), Step::Index(i)) => {
                    v.remove(*i);
                }
                _ => {}
            }
        }
        // Replace a value (a number most likely) by an extreme or a wrong type.
        1 | 2 => {
            // Prefer numbers: walk to a numeric path if there is one.
            let numeric: Vec<&Vec<Step>> = all
                .iter()
                .filter(|p| matches!(get(doc, p), Some(Value::Float(_) | Value::Integer(_))))
                .collect();
            let target = if kind % 7 == 1 && !numeric.is_empty() {
                numeric[(a % numeric.len() as u64) as usize].clone()
            } else {
                path
            };
            if let Some(v) = get_mut(doc, &target) {
                *v = replacement(b);
            }
        }
        // Wrong vector length: grow or shrink an array.
        3 => {
            let arrays: Vec<Vec<Step>> = all
                .into_iter()
                .filter(|p| matches!(get(doc, p), Some(Value::Array(_))))
                .collect();
            if let Some(p) = arrays.get((a % arrays.len().max(1) as u64) as usize)
                && let Some(Value::Array(v)) = get_mut(doc, p)
            {
                if b.is_multiple_of(2) && !v.is_empty() {
                    v.pop();
                } else {
                    let x = v.first().cloned().unwrap_or(Value::Float(0.0));
                    v.push(x);
                }
            }
        }
        // Swap the bounds of a pair (state box, controls) or x0 with goal.
        4 => {
            let pairs = [
                ("state_min", "state_max"),
                ("u_min", "u_max"),
                ("x0", "goal"),
                ("x0", "state_max"),
                ("goal", "state_min"),
            ];
            let (p, q) = pairs[(b % pairs.len() as u64) as usize];
            if let Some(Value::Table(t)) = doc.get_mut("problem")
                && let (Some(x), Some(y)) = (t.get(p).cloned(), t.get(q).cloned())
            {
                t.insert(p.into(), y);
                t.insert(q.into(), x);
            }
        }
        // An unknown key in some table.
        5 => {
            let tables: Vec<Vec<Step>> = std::iter::once(Vec::new())
                .chain(all)
                .filter(|p| matches!(get(doc, p), Some(Value::Table(_))))
                .collect();
            if let Some(Value::Table(t)) = get_mut(doc, &tables[(a % tables.len() as u64) as usize])
            {
                t.insert("unknown_key".into(), replacement(b));
            }
        }
        // Set the goal tolerance huge or the horizon enormous (the sizes the loader bounds).
        _ => {
            if let Some(Value::Table(t)) = doc.get_mut("problem") {
                let keys = ["goal_tol", "t_max", "dt"];
                let k = keys[(a % 3) as usize];
                let values = [10.0, 1e5, 1e9, 1e-9, 2.5e-9, 1e6];
                t.insert(k.into(), Value::Float(values[(b % 6) as usize]));
            }
        }
    }
}

/// The plane an obstacle of `doc` is drawn in: the start, the goal and the state box of its
/// first two coordinates (a unit square about the origin where the file lacks them).
fn plane_of(doc: &Value) -> ([f64; 2], [f64; 2], [f64; 2], [f64; 2]) {
    let pair = |key: &str, default: [f64; 2]| {
        let v = doc.get("problem").and_then(|p| p.get(key));
        let at = |i: usize| {
            v.and_then(|v| v.get(i))
                .and_then(|x| x.as_float().or_else(|| x.as_integer().map(|i| i as f64)))
                .filter(|x| x.is_finite() && x.abs() < 1e6)
        };
        [at(0).unwrap_or(default[0]), at(1).unwrap_or(default[1])]
    };
    (
        pair("x0", [0.0, 0.0]),
        pair("goal", [1.0, 1.0]),
        pair("state_min", [-1.0, -1.0]),
        pair("state_max", [1.0, 1.0]),
    )
}

fn floats(v: &[f64]) -> Value {
    Value::Array(v.iter().map(|&x| Value::Float(x)).collect())
}

fn table(entries: Vec<(&str, Value)>) -> Value {
    Value::Table(
        entries
            .into_iter()
            .map(|(k, v)| (k.to_string(), v))
            .collect(),
    )
}

/// A well-formed obstacle of shape `pick % 3` (box, disc, polygon) about `c` with half-size
/// `r`, on the default axes.
fn shape_at(pick: u64, c: [f64; 2], r: f64) -> Value {
    match pick % 3 {
        0 => table(vec![
            ("min", floats(&[c[0] - r, c[1] - r])),
            ("max", floats(&[c[0] + r, c[1] + r])),
        ]),
        1 => table(vec![("center", floats(&c)), ("radius", Value::Float(r))]),
        _ => table(vec![(
            "vertices",
            Value::Array(vec![
                floats(&[c[0] - r, c[1] - r]),
                floats(&[c[0] + r, c[1] - r]),
                floats(&[c[0], c[1] + r]),
                floats(&[c[0], c[1]]),
            ]),
        )]),
    }
}

/// The `[[obstacles]]` array of `doc`, created (empty) if need be; `None` when the file
/// has a non-array there or is not a table.
fn obstacles_of(doc: &mut Value) -> Option<&mut Vec<Value>> {
    let t = doc.as_table_mut()?;
    match t
        .entry("obstacles")
        .or_insert_with(|| Value::Array(Vec::new()))
    {
        Value::Array(a) => Some(a),
        _ => None,
    }
}

/// One obstacle mutation of `doc`, chosen by `(kind, a, b)`: obstacles of every shape added
/// (some valid, some about the start or over the goal), broken shapes (two shapes, none,
/// swapped corners, degenerate polygons, wrong lengths, extreme and non-finite sizes), axes
/// that are no state, repeated or of the wrong count, counts at and beyond the limits,
/// names that clash, `[collision] checks_per_step` at and beyond its range, and tables
/// written as arrays.
pub fn mutate_obstacles(doc: &mut Value, kind: u64, a: u64, b: u64) {
    let (x0, goal, lo, hi) = plane_of(doc);
    let width = (hi[0] - lo[0]).min(hi[1] - lo[1]).abs().max(1e-3);
    // A point of the box: a fraction a/16 along x, b/16 along y.
    let at = |a: u64, b: u64| {
        [
            lo[0] + (hi[0] - lo[0]) * (a % 17) as f64 / 16.0,
            lo[1] + (hi[1] - lo[1]) * (b % 17) as f64 / 16.0,
        ]
    };
    let sizes = [0.02, 0.1, 0.25, 1.0, 0.0, -0.1, 1e-300, 1e7];
    let size = |pick: u64| width * sizes[(pick % sizes.len() as u64) as usize];
    match kind % 10 {
        // A well-formed obstacle somewhere in the box (often valid).
        0 | 1 => {
            let o = shape_at(
                b,
                at(a, a >> 8),
                width * [0.02, 0.1, 0.25][(b >> 4) as usize % 3],
            );
            if let Some(list) = obstacles_of(doc) {
                list.push(o);
            }
        }
        // About the start, or over the goal (the whole ball or a part of it).
        2 => {
            let near = if a.is_multiple_of(2) { x0 } else { goal };
            let tol = doc
                .get("problem")
                .and_then(|p| p.get("goal_tol"))
                .and_then(Value::as_float)
                .unwrap_or(0.1);
            let r = [0.5 * tol, 1.5 * tol, 3.0 * tol, size(b)][(a >> 1) as usize % 4];
            let offset = [0.0, 0.5 * tol, r][(b >> 3) as usize % 3];
            let o = shape_at(b, [near[0] + offset, near[1]], r);
            if let Some(list) = obstacles_of(doc) {
                list.push(o);
            }
        }
        // A broken shape.
        3 => {
            let c = at(a, b);
            let r = size(b >> 8);
            let broken = match b % 9 {
                0 => table(vec![
                    ("min", floats(&[c[0], c[1]])),
                    ("max", floats(&[c[0] + r, c[1] + r])),
                    ("radius", Value::Float(r)),
                ]),
                1 => table(vec![("name", Value::String("bare".into()))]),
                2 => table(vec![
                    ("min", floats(&[c[0] + r, c[1]])),
                    ("max", floats(&[c[0], c[1] + r])),
                ]),
                3 => table(vec![(
                    "vertices",
                    Value::Array(vec![
                        floats(&[c[0], c[1]]),
                        floats(&[c[0] + 0.1, c[1] + 0.3]),
                        floats(&[c[0] + 0.2, c[1] + 0.6]),
                    ]),
                )]),
                4 => table(vec![(
                    "vertices",
                    Value::Array(vec![floats(&[c[0], c[1]]), floats(&[c[0] + r, c[1]])]),
                )]),
                5 => table(vec![
                    ("center", floats(&[c[0]])),
                    ("radius", Value::Float(r)),
                ]),
                6 => table(vec![("center", floats(&c)), ("radius", replacement(a))]),
                7 => table(vec![("min", floats(&c)), ("max", replacement(a))]),
                _ => table(vec![("vertices", replacement(a))]),
            };
            if let Some(list) = obstacles_of(doc) {
                list.push(broken);
            }
        }
        // Axes: none valid, repeated, out of range, of the wrong type or count.
        4 => {
            let choices = [
                Value::Array(vec![Value::Integer(1), Value::Integer(0)]),
                Value::Array(vec![Value::Integer(0), Value::Integer(0)]),
                Value::Array(vec![Value::Integer(2), Value::Integer(1)]),
                Value::Array(vec![Value::Integer(0), Value::Integer(i64::MAX)]),
                Value::Array(vec![Value::Integer(-1), Value::Integer(1)]),
                Value::Array(vec![Value::Float(0.5), Value::Integer(1)]),
                Value::Array(vec![Value::String("x".into()), Value::String("v".into())]),
                Value::Array(vec![Value::Integer(0)]),
                Value::Array(vec![
                    Value::Integer(0),
                    Value::Integer(1),
                    Value::Integer(2),
                ]),
                Value::Array(vec![]),
                Value::String("x".into()),
            ];
            let axes = choices[(b % choices.len() as u64) as usize].clone();
            let mut o = shape_at(a, at(a >> 4, a >> 12), width * 0.05);
            o.as_table_mut().unwrap().insert("axes".into(), axes);
            if let Some(list) = obstacles_of(doc) {
                list.push(o);
            }
        }
        // Sizes of the obstacles or an existing obstacle's number set to an extreme.
        5 => {
            if let Some(list) = obstacles_of(doc) {
                if list.is_empty() {
                    list.push(shape_at(a, at(a >> 4, a >> 12), width * 0.05));
                }
                let k = (a % list.len() as u64) as usize;
                let mut numbers = Vec::new();
                paths(&list[k], &mut Vec::new(), &mut numbers);
                numbers.retain(|p| {
                    matches!(get(&list[k], p), Some(Value::Float(_) | Value::Integer(_)))
                });
                if let Some(p) = numbers.get((b % numbers.len().max(1) as u64) as usize)
                    && let Some(v) = get_mut(&mut list[k], p)
                {
                    *v = replacement(b >> 8);
                }
            }
        }
        // Counts at and beyond the limits: obstacles, polygon vertices.
        6 => {
            let counts = [1000, 1001, 2000];
            let n = counts[(b % 3) as usize];
            if a.is_multiple_of(2) {
                if let Some(list) = obstacles_of(doc) {
                    for k in 0..n {
                        let c = [
                            lo[0] + (hi[0] - lo[0]) * (k as f64 + 0.5) / n as f64,
                            lo[1] + 1e-3 * width,
                        ];
                        list.push(shape_at(0, c, 1e-4 * width));
                    }
                }
            } else {
                let c = at(a >> 4, a >> 12);
                let r = width * 0.05;
                let vertices = (0..n)
                    .map(|k| {
                        let t = std::f64::consts::TAU * k as f64 / n as f64;
                        floats(&[c[0] + r * t.cos(), c[1] + r * t.sin()])
                    })
                    .collect();
                if let Some(list) = obstacles_of(doc) {
                    list.push(table(vec![("vertices", Value::Array(vertices))]));
                }
            }
        }
        // [collision] checks_per_step.
        7 => {
            let values = [
                Value::Integer(0),
                Value::Integer(1),
                Value::Integer(64),
                Value::Integer(65),
                Value::Integer(-1),
                Value::Integer(4294967295),
                Value::Integer(i64::MAX),
                Value::Float(1.5),
                Value::Float(f64::NAN),
                Value::String("4".into()),
                Value::Boolean(true),
            ];
            let v = values[(b % values.len() as u64) as usize].clone();
            if let Some(t) = doc.as_table_mut() {
                t.insert("collision".into(), table(vec![("checks_per_step", v)]));
            }
        }
        // Names: duplicate, a default name taken, not a plain file name.
        8 => {
            let names = ["wall", "obstacle1", "../up", "", "a b", "wall"];
            if let Some(list) = obstacles_of(doc) {
                for k in 0..2 {
                    let mut o = shape_at(a >> k, at(a >> (4 + k), b >> (8 + k)), width * 0.02);
                    if !(b >> k).is_multiple_of(3) {
                        let name = names[((a >> (2 * k)) % names.len() as u64) as usize];
                        o.as_table_mut()
                            .unwrap()
                            .insert("name".into(), Value::String(name.into()));
                    }
                    list.push(o);
                }
            }
        }
        // A table written as an array of its values (serde would read it by position).
        _ => {
            let mut all = Vec::new();
            paths(doc, &mut Vec::new(), &mut all);
            let tables: Vec<Vec<Step>> = all
                .into_iter()
                .filter(|p| matches!(get(doc, p), Some(Value::Table(_))))
                .collect();
            if let Some(p) = tables.get((a % tables.len().max(1) as u64) as usize)
                && let Some(v) = get_mut(doc, p)
                && let Value::Table(t) = v.clone()
            {
                *v = Value::Array(t.into_iter().map(|(_, x)| x).collect());
            }
        }
    }
}

/// Text-level damage: cut the file short, or insert garbage bytes.
pub fn damage(text: &str, kind: u64, a: u64) -> String {
    let mut at = (a % (text.len() as u64 + 1)) as usize;
    while !text.is_char_boundary(at) {
        at -= 1;
    }
    match kind % 4 {
        0 => text[..at].to_string(),
        1 => format!("{}\u{0}\u{7f}]]=[\"{}", &text[..at], &text[at..]),
        2 => format!("{}[[[{}", &text[..at], &text[at..]),
        _ => format!("{}{}", &text[..at], "[".repeat(10_000)),
    }
}

/// A mutant: which file, text-level damage or not, and up to three mutations.
pub fn mutant(files: &[(String, String)], genes: &[u64; 8]) -> (String, String) {
    let (name, text) = &files[(genes[0] % files.len() as u64) as usize];
    let mut doc: Value = toml::from_str(text).expect("shipped files parse");
    let rounds = 1 + genes[1] % 3;
    for r in 0..rounds as usize {
        mutate(
            &mut doc,
            genes[2 + 2 * r],
            genes[3 + 2 * r],
            genes[1].rotate_left(r as u32 * 8),
        );
    }
    let mut out = toml::to_string(&doc).expect("a TOML value serialises");
    if genes[7].is_multiple_of(8) {
        out = damage(&out, genes[7] / 8, genes[6]);
    }
    (name.clone(), out)
}

/// [`mutant`] whose rounds are obstacle mutations ([`mutate_obstacles`]) one time in three
/// (chosen by the round's gene).
pub fn mutant_with_obstacles(files: &[(String, String)], genes: &[u64; 8]) -> (String, String) {
    let (name, text) = &files[(genes[0] % files.len() as u64) as usize];
    let mut doc: Value = toml::from_str(text).expect("shipped files parse");
    let rounds = 1 + genes[1] % 3;
    for r in 0..rounds as usize {
        let (kind, a, b) = (
            genes[2 + 2 * r],
            genes[3 + 2 * r],
            genes[1].rotate_left(r as u32 * 8),
        );
        if kind.is_multiple_of(3) {
            mutate_obstacles(&mut doc, kind / 3, a, b);
        } else {
            mutate(&mut doc, kind / 3, a, b);
        }
    }
    let mut out = toml::to_string(&doc).expect("a TOML value serialises");
    if genes[7].is_multiple_of(8) {
        out = damage(&out, genes[7] / 8, genes[6]);
    }
    (name.clone(), out)
}
