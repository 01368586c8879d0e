//! Colours and line widths, so a solver looks the same in every view.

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

/// The colour of a planner or solver: a stable function of its name (FNV-1a into the palette),
/// so the tree, best path, control, cost and gap of one planner share a colour across runs.
pub fn color_for(name: &str) -> Color {
    let hash = name.bytes().fold(0xcbf2_9ce4_8422_2325_u64, |h, b| {
        (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
    });
    let [r, g, b] = PALETTE[(hash % PALETTE.len() as u64) as usize];
    Color::from_rgb(r, g, b)
}

/// `color` with opacity `alpha` (0 = transparent, 255 = opaque).
pub fn with_alpha(color: Color, alpha: u8) -> Color {
    let [r, g, b, _] = color.to_array();
    Color::from_unmultiplied_rgba(r, g, b, alpha)
}

/// Tree edges: thin and translucent, so dense trees stay legible.
pub const TREE_ALPHA: u8 = 110;
/// Tree edge half-width in UI points.
pub fn tree_radius() -> Radius {
    Radius::new_ui_points(0.5)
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
/// Colour of the scene outline (state box).
pub const OUTLINE: Color = Color(Rgba32::from_rgb(200, 200, 200));
/// Colour of the goal ball.
pub const GOAL: Color = Color(Rgba32::from_rgb(80, 220, 120));
/// Colour of the start point.
pub const START: Color = Color(Rgba32::from_rgb(255, 255, 255));
