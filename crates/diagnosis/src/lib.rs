//! Sim-to-real gap diagnosis of the QUALITYRAIL model on a rig campaign
//! (`qualityrail_campaign::format`).
//!
//! - [`series`]: the model integrated in time along each measured run, the residual and
//!   its split into a low band (moving average) and a high band.
//! - [`phases`]: the braking phases (free rolling, ramp, hold at lock, release) of every
//!   sample, from the campaign's time structure.
//! - [`metric`]: the gap metric (time-domain low band + phase-independent high-band
//!   power), per braking unit and pooled, and the noise floor.
//! - [`rate`]: the analysis rate (runs recorded above it diagnosed on block means).
//! - [`recorder`]: the force channel's response against the slip's (a low-pass the force
//!   passes and the slip does not), fitted once with the base model and applied to every
//!   held-out score.
//! - [`noise`]: every run's measurement noise (force, slip through the curve's slope)
//!   from its free rolling, and the whitening of the residual it gives the metric.
//! - [`spikes`]: isolated force spikes (a recorder's glitches), given no weight in the
//!   whitened scores, joint fits and floor.
//! - [`spectrum`]: residual spectra and spectral lines.
//! - [`locate`]: WHERE the gap lies: binned residual maps judged against the noise.
//! - [`candidates`]: the effect library on the model side and the fit of each candidate.
//! - [`joint`]: the joint time-domain fit of an effect with the base laws.
//! - [`skew`]: the recording's channel skew against a fitted model, for the fit.
//! - [`diagnose`](mod@diagnose): the whole diagnosis and its JSON result.
//! - [`bench`](mod@bench): the check on rig campaigns whose effect is withheld.
//!
//! Units: forces N, loads N, speeds m/s, times s, frequencies Hz; slips dimensionless.
//! Gaps are reported both in N and relative to the held-out peak force (1).
#![warn(missing_docs)]

pub mod bench;
pub mod candidates;
pub mod diagnose;
pub mod joint;
pub mod locate;
pub mod metric;
pub mod noise;
pub mod phases;
pub mod rate;
pub mod recorder;
pub mod series;
pub mod skew;
pub mod spectrum;
pub mod spikes;

pub use diagnose::{diagnose, Diagnosis, Options};
