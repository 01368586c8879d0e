//! Where the phase plane's path labels go. A line strip's own label sits at the same spot of
//! every strip of a similar shape, so the labels of paths that share their start and end, or
//! lie on top of each other (the QP and Pontryagin), piled up. Instead each labelled path of
//! a recording carries its label on a point of its own (a `Points2D` on the path's entity) at
//! its own fraction of the way along: 1/6, 2/6, ..., 5/6 by order of first use, then again.

use std::collections::BTreeMap;
use std::sync::{Mutex, PoisonError};

use rerun::{RecordingStream, StoreId};

/// How many distinct label positions there are before they repeat.
const SLOTS: usize = 5;

/// Names labelled so far, per recording, in order of first use.
static ORDER: Mutex<BTreeMap<StoreId, Vec<String>>> = Mutex::new(BTreeMap::new());

/// The fraction of the way along a path at which `name`'s label goes in `rec`'s recording:
/// `(k mod 5 + 1) / 6` for the k-th name labelled (0-based); 1/2 on a disabled stream.
pub fn fraction(rec: &RecordingStream, name: &str) -> f64 {
    let Some(info) = rec.store_info() else {
        return 0.5;
    };
    let mut all = ORDER.lock().unwrap_or_else(PoisonError::into_inner);
    let names = all.entry(info.store_id).or_default();
    let k = match names.iter().position(|n| n == name) {
        Some(k) => k,
        None => {
            names.push(name.to_owned());
            names.len() - 1
        }
    };
    fraction_of(k)
}

/// `(k mod 5 + 1) / 6`.
pub fn fraction_of(k: usize) -> f64 {
    (k % SLOTS + 1) as f64 / (SLOTS + 1) as f64
}

/// The vertex of `strip` at `fraction` of its vertices (rounded), `None` if it is empty.
pub fn anchor(strip: &[[f32; 2]], fraction: f64) -> Option<[f32; 2]> {
    let last = strip.len().checked_sub(1)?;
    let at = (fraction.clamp(0.0, 1.0) * last as f64).round() as usize;
    strip.get(at.min(last)).copied()
}

/// Drops what was kept for `rec`'s recording (when the recording is finished or dropped).
pub(crate) fn forget(rec: &RecordingStream) {
    if let Some(info) = rec.store_info() {
        ORDER
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
            .remove(&info.store_id);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fractions_spread_then_repeat() {
        let f: Vec<f64> = (0..7).map(fraction_of).collect();
        let sixth = 1.0 / 6.0;
        for (k, v) in f.iter().enumerate() {
            assert!((v - sixth * ((k % 5 + 1) as f64)).abs() < 1e-12, "{k}: {v}");
        }
    }

    #[test]
    fn anchors_are_vertices_of_the_strip() {
        let strip: Vec<[f32; 2]> = (0..11).map(|i| [i as f32, 0.0]).collect();
        assert_eq!(anchor(&strip, 0.5), Some([5.0, 0.0]));
        assert_eq!(anchor(&strip, 1.0 / 6.0), Some([2.0, 0.0]));
        assert_eq!(anchor(&strip, 2.0), Some([10.0, 0.0]));
        assert_eq!(anchor(&[], 0.5), None);
    }
}
