//! Colours and line widths, so a solver looks the same in every view.

use std::sync::{Mutex, PoisonError};

use rerun::{Color, Radius, Rgba32};

/// A qualitative palette (Tableau 10) that stays readable on the viewer's dark background.
const PALETTE: [[u8; 3]; 10] = [
    [78, 121, 167],
    [242, 142, 43],
    [89, 161, 79],
    [225, 87, 89],
    [118, 183, 178],
    [237, 201, 72],
    [176, 122, 161],
    [255, 157, 167],
    [156, 117, 95],
    [186, 176, 172],
];

/// Names in order of first use; a name's colour is the palette entry at its position.
static ASSIGNED: Mutex<Vec<String>> = Mutex::new(Vec::new());

/// The colour of a planner or solver, the same in its tree, best path, control, cost and gap.
///
/// Palette entries are handed out in order of first use within the process, so up to ten
/// names get distinct colours, and a program that logs its solvers in a fixed order gets the
/// same colours every run.
pub fn color_for(name: &str) -> Color {
    let mut assigned = ASSIGNED.lock().unwrap_or_else(PoisonError::into_inner);
    let index = match assigned.iter().position(|n| n == name) {
        Some(i) => i,
        None => {
            assigned.push(name.to_owned());
            assigned.len() - 1
        }
    };
    let [r, g, b] = PALETTE[index % PALETTE.len()];
    Color::from_rgb(r, g, b)
}

/// `color` with opacity `alpha` (0 = transparent, 255 = opaque).
pub fn with_alpha(color: Color, alpha: u8) -> Color {
    let [r, g, b, _] = color.to_array();
    Color::from_unmultiplied_rgba(r, g, b, alpha)
}

/// Tree edges: thin and faint, so a tree of 10^5 edges stays a shaded area behind the paths
/// instead of burying them.
pub const TREE_ALPHA: u8 = 70;
/// Tree edge half-width in UI points.
pub fn tree_radius() -> Radius {
    Radius::new_ui_points(0.4)
}
/// Draw order of the tree edges: behind everything else of the phase plane (Rerun draws
/// larger values on top; its defaults are 10 for boxes, 20 for line strips, 30 for points).
pub const TREE_DRAW_ORDER: f32 = 5.0;
/// Draw order of the obstacles: under the tree (and above nothing else of the plane).
pub const OBSTACLE_DRAW_ORDER: f32 = 3.0;
/// Draw order of the best paths: above the tree, the references and the outlines.
pub const BEST_PATH_DRAW_ORDER: f32 = 25.0;
/// Draw order of a polished path: above the raw best path it was polished from.
pub const POLISHED_PATH_DRAW_ORDER: f32 = 26.0;
/// Draw order of the checked states of a best path: above the paths.
pub const CHECKED_DRAW_ORDER: f32 = 27.0;
/// Radius of the checked states of a best path, in UI points.
pub fn checked_radius() -> Radius {
    Radius::new_ui_points(2.5)
}
/// Best-path and reference half-width in UI points.
pub fn path_radius() -> Radius {
    Radius::new_ui_points(1.5)
}
/// Scene outline (state box, goal ball) half-width in UI points.
pub fn outline_radius() -> Radius {
    Radius::new_ui_points(1.0)
}
/// Start point radius in UI points.
pub fn start_radius() -> Radius {
    Radius::new_ui_points(4.0)
}
/// Size of the improvement markers of the cost and gap plots, in UI points.
pub const MARKER_SIZE: f32 = 5.0;
/// Width of the cost, gap and control series lines, in UI points (a 1-point line is drawn
/// as a faint blend of its colour and the background).
pub const SERIES_WIDTH: f32 = 2.0;

/// The colour of a planner's polished result: its own colour, darkened by a third, so it
/// reads as the same planner and stands apart from the raw path under it.
pub fn polished_color(planner: &str) -> Color {
    let [r, g, b, a] = color_for(planner).to_array();
    let dark = |c: u8| u8::try_from(u16::from(c) * 2 / 3).unwrap_or(c);
    Color::from_unmultiplied_rgba(dark(r), dark(g), dark(b), a)
}

/// Opacity of an anytime band's edge lines (the percentiles of the trials), out of 255.
pub const BAND_ALPHA: u8 = 110;

/// Width of an anytime band's edge lines, in UI points.
pub const BAND_WIDTH: f32 = 1.0;
/// Colour of the scene outline (state box): a mid grey, visible on the native viewer's dark
/// background and on the web viewer's light one.
pub const OUTLINE: Color = Color(Rgba32::from_rgb(128, 128, 128));
/// Colour of an obstacle's outline: a muted rose grey, apart from the state box's neutral
/// grey and from the planners' palette.
pub const OBSTACLE: Color = Color(Rgba32::from_rgb(170, 135, 135));
/// Opacity of the hatch that fills an obstacle, out of 255.
pub const OBSTACLE_FILL_ALPHA: u8 = 90;
/// Colour of the hatch that fills an obstacle: its outline's colour, translucent.
pub fn obstacle_fill() -> Color {
    with_alpha(OBSTACLE, OBSTACLE_FILL_ALPHA)
}
/// Half-width of the hatch lines that fill an obstacle, in UI points: wide enough that the
/// chords of an obstacle of the usual size merge into a fill.
pub fn obstacle_fill_radius() -> Radius {
    Radius::new_ui_points(1.5)
}
/// Colour of the goal ball.
pub const GOAL: Color = Color(Rgba32::from_rgb(80, 220, 120));
/// Colour of the start point (mid grey, like the outline: white vanished on a light theme).
pub const START: Color = Color(Rgba32::from_rgb(110, 110, 110));

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn distinct_names_get_distinct_colours_and_a_name_keeps_its_colour() {
        let names = ["style-a", "style-b", "style-c", "style-d"];
        let first: Vec<Color> = names.iter().map(|n| color_for(n)).collect();
        for (i, a) in first.iter().enumerate() {
            for b in &first[i + 1..] {
                assert_ne!(a, b);
            }
        }
        let again: Vec<Color> = names.iter().map(|n| color_for(n)).collect();
        assert_eq!(first, again);
    }
}
