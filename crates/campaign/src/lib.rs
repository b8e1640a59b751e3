//! QUALITYRAIL test campaigns: braked-wheel rig data in the pinned campaign CSV format.
//!
//! - [`format`](mod@format): the format (columns, units, sign convention) and the in-memory
//!   [`Campaign`] of [`Run`]s (one vector per column, rows ordered by time).
//! - [`read`]: the reader, with every error located by line and column and rows left
//!   out on purpose (non-finite values) counted in [`SkippedRows`].
//! - [`units`]: the check that every run is in the format's units and sign convention
//!   (the reader's last step).
//! - [`dead`]: runs whose slip or force channel is dead (one constant value), left out
//!   with a note.
//! - [`clipping`]: a force channel held at its recorder's range (its extreme value
//!   repeated exactly), named in a note.
//! - [`write`](mod@write): the writer (fixed decimal places, deterministic text).
//! - [`raw`]: raw rig channels (wheel speed instead of slip): reader, writer, and the
//!   campaign they give with a known rolling radius (the kinematic slip of the model).
//! - [`scenario`]: grouping runs into [`Scenario`]s (by the `scenario` column, or by
//!   nominal load, speed and wetness), readable stable names, selection by name.
//! - [`rig`]: the virtual rig, a time-domain simulation of the braked wheel towed at
//!   constant speed, with the QUALITYRAIL model as the truth.
//! - [`effects`]: the truth-side effects the rig can add (rolling resistance, relaxation
//!   lag, judder, thermal drift, sliding-velocity dependence, asymmetry, load oscillation).
//!
//! Units: SI throughout (N, m/s, s, m, N·m, kg·m²); slip and wetness dimensionless.
//! Sign convention ISO 8855 (as the FMU): slip s = (ω·R − V)/|V|, braking is negative
//! slip and negative force, −1 = locked wheel.
#![warn(missing_docs)]

pub mod clipping;
pub mod dead;
pub mod effects;
pub mod error;
pub mod format;
mod lines;
pub mod raw;
pub mod read;
pub mod rig;
pub mod scenario;
#[cfg(test)]
mod test_runs;
pub mod units;
pub mod write;

pub use dead::DeadChannel;
pub use effects::{Effect, Effects, Form, FormPool, RigEffect};
pub use error::CampaignError;
pub use format::{Campaign, Run, Sample, SkippedRow, SkippedRows, TimeOrder, TimeOrderOfRun};
pub use rig::{RigConfig, ScenarioSpec};
pub use scenario::Scenario;
