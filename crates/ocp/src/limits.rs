//! The stated limits on every size and magnitude a problem file can set.
//!
//! Each limit is checked while the file is validated, before anything is allocated or
//! run, and a value beyond it is refused with the file, the key and the limit. They are far
//! above every shipped problem (the largest horizon is cart_pole's 100 000 steps) and well
//! below what would exhaust memory or run for hours: a mistyped number is refused, not run.

/// Largest problem file read, in bytes (the shipped files are below 20 KB).
pub const MAX_FILE_BYTES: u64 = 4 << 20;

/// Largest |value| of a state bound, the start or the goal. A box of ±1e200 is a typo, and
/// beyond this distances and Gramians lose every significant digit.
pub const MAX_STATE_MAGNITUDE: f64 = 1e6;

/// Largest |value| of a control bound (the integer part of the mixed sampler draws from
/// ceil(u_min)..=floor(u_max)).
pub const MAX_CONTROL_MAGNITUDE: f64 = 1e6;

/// Largest |value| of a system parameter (omega, mu, g, masses, ...).
pub const MAX_PARAMETER_MAGNITUDE: f64 = 1e6;

/// Smallest time step `problem.dt` (s).
pub const MIN_DT: f64 = 1e-6;

/// Largest `problem.dt` and `problem.t_max` (s).
pub const MAX_DURATION: f64 = 1e6;

/// Largest N = floor(t_max / dt): the planners' default iteration budget and the range of
/// horizons the references search. A tree of this many nodes takes about 100 MB.
pub const MAX_HORIZON_STEPS: usize = 1_000_000;

/// Largest N = floor(t_max / dt) of a linear system: `compare` and `reference
/// --best-horizon` search the QP's best horizon over N <= t_max / dt, and one QP of this
/// many steps takes about a second and 250 MB (measured on the oscillator).
pub const MAX_QP_HORIZON_STEPS: usize = 100_000;

/// Smallest and largest weight of `problem.cost_weights`.
pub const COST_WEIGHT_RANGE: (f64, f64) = (1e-6, 1e6);

/// Largest `problem.time_weight` (the same scale as the largest cost weight).
pub const MAX_TIME_WEIGHT: f64 = 1e6;

/// Range of `integrator.rtol` and `integrator.atol` (dopri5): below 1e-14 the adaptive
/// step shrinks to round-off and never finishes.
pub const DOPRI5_TOLERANCE_RANGE: (f64, f64) = (1e-14, 1.0);

/// Largest `integrator.steps` (rk4 sub-steps per dt).
pub const MAX_RK4_STEPS: u32 = 1000;

/// Largest `trials` of an experiment (and of `--trials`).
pub const MAX_TRIALS: u32 = 1_000_000;

/// Most `checkpoints` of an experiment.
pub const MAX_CHECKPOINTS: usize = 100;

/// Most `peers` of an experiment, planners of an experiment, and `[[checks]]`.
pub const MAX_LIST_ENTRIES: usize = 1000;

/// Longest problem `name` (it names the report folder and the recording file).
pub const MAX_NAME_LEN: usize = 64;

/// Most `[[obstacles]]` of a file: every planner step checks each of them at every checked
/// instant, and the global reference branches on each.
pub const MAX_OBSTACLES: usize = 1000;

/// Most vertices of one polygon obstacle.
pub const MAX_POLYGON_VERTICES: usize = 1000;

/// Largest `[collision] checks_per_step`.
pub const MAX_CHECKS_PER_STEP: u32 = 64;

/// Largest `[collision] best_horizon_max_steps`: one branch and bound per N.
pub const MAX_GLOBAL_BEST_HORIZON_STEPS: u32 = 1000;
