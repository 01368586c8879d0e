//! Parameter sweeps: a grid of planner configurations (planner keys × values) run on one
//! experiment of a problem file through the comparison pipeline, optionally sharded into
//! deterministic slices of the (cell, trial) list and merged back.

pub mod grid;
