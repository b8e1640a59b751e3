//! A simulation along sampled inputs that reuses what repeats from sample to sample.
//!
//! Along a measured run the load, speed and wetness often hold for many samples and the
//! time step takes a few values only, so the defining points, the curve through them and
//! the states' decay factors over a step (exponentials of the step and the speed) recur.
//! [`Stepper::output_and_advance`] keeps the points and the curve of the last load, speed
//! and wetness and a small table of decay factors by step and speed, and equals
//! [`Model::output`] followed by [`Model::advance`] bit for bit.

use crate::curve::{Curve, DefiningPoints};
use crate::effects::{self, Decays};
use crate::model::{Model, Operating, Outputs};
use crate::state::TyreState;

/// Entries of the table of decay factors (a power of two).
const DECAY_SLOTS: usize = 16;

/// The points of one load, speed and wetness, with the curve through them.
#[derive(Clone, Copy, Debug)]
struct Held {
    /// Bit patterns of the bounded load (N), speed (m/s) and wetness (1).
    key: [u64; 3],
    /// The defining points there (1).
    points: DefiningPoints,
    /// The curve through them: as the base model builds it, or sanitized as the effects
    /// build theirs.
    curve: Curve,
}

/// A model stepped along sampled inputs (see the module documentation). Made for one
/// model; it holds no tyre state (that stays the caller's [`TyreState`]).
#[derive(Clone, Debug)]
pub struct Stepper<'m> {
    model: &'m Model,
    held: Option<Held>,
    /// Decay factors by the bit patterns of (step (s), bounded speed (m/s)).
    decays: [Option<((u64, u64), Decays)>; DECAY_SLOTS],
}

impl<'m> Stepper<'m> {
    /// A stepper for `model`, with nothing computed yet.
    pub fn new(model: &'m Model) -> Stepper<'m> {
        Stepper { model, held: None, decays: [None; DECAY_SLOTS] }
    }

    /// [`Model::output`] at `state` and `op`, then [`Model::advance`] of `state` over
    /// `h_s` (s) with `op` held (as [`Model::output_and_advance`]): equal to those two
    /// calls bit for bit.
    #[inline(always)]
    pub fn output_and_advance(&mut self, state: &mut TyreState, op: &Operating, h_s: f64) -> Outputs {
        let op = &op.bounded();
        let decays = self.decays_of(op, h_s);
        let model = self.model;
        let held = held_at(model, &mut self.held, op);
        if model.effects_on() {
            effects::step::<effects::AllOutputs>(model, state, op, h_s, held.points, Some(&held.curve), &decays)
        } else {
            model.base_step(state, op, &held.curve, decays.force)
        }
    }

    /// [`Stepper::output_and_advance`]'s force and peak slip, bit for bit, without the
    /// other outputs (μ's division and the tangent slip's square root are not made):
    /// the step of a prediction that keeps only the force.
    #[inline(always)]
    pub fn force_and_advance(&mut self, state: &mut TyreState, op: &Operating, h_s: f64) -> StepForce {
        let op = &op.bounded();
        let decays = self.decays_of(op, h_s);
        let model = self.model;
        let held = held_at(model, &mut self.held, op);
        let (force_n, x1) = if model.effects_on() {
            effects::step::<effects::ForceOnly>(model, state, op, h_s, held.points, Some(&held.curve), &decays)
        } else {
            model.base_force_step(state, op, &held.curve, decays.force)
        };
        StepForce { force_n, x1 }
    }

    /// [`Model::steady_force`] (N) at `op`, bit for bit, with the points and the curve held
    /// while load, speed and wetness hold (the steady force along a run's samples).
    #[inline(always)]
    pub fn steady_force(&mut self, op: &Operating) -> f64 {
        let op = &op.bounded();
        let model = self.model;
        let held = held_at(model, &mut self.held, op);
        if model.effects_on() {
            effects::steady_force_with(model, op, held.points, Some(&held.curve))
        } else {
            crate::model::base_outputs(op, &held.curve)[0]
        }
    }

    /// The decay factors of a step of `h_s` (s) at bounded `op`'s speed: from the table,
    /// or computed (then kept in the slot of their key).
    #[inline(always)]
    fn decays_of(&mut self, op: &Operating, h_s: f64) -> Decays {
        let key = (h_s.to_bits(), op.speed_mps.to_bits());
        let slot = slot_of(key);
        match self.decays[slot] {
            Some((k, d)) if (k.0 == key.0) & (k.1 == key.1) => d,
            _ => {
                let d = Decays::of(self.model, op, h_s);
                self.decays[slot] = Some((key, d));
                d
            }
        }
    }
}

/// The prevailing outputs of a step that a prediction of the force needs
/// ([`Stepper::force_and_advance`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepForce {
    /// Longitudinal force (N), as [`Outputs::force_n`].
    pub force_n: f64,
    /// Current peak slip x1 (1), as [`Outputs::x1`].
    pub x1: f64,
}

/// The points and curve of `model` at bounded `op`'s load, speed and wetness: those in
/// `held` if they are for these inputs, else fresh ones (then held). The key is compared
/// field by field with the inputs' bits, not as an array built on the stack: a
/// vector load of the three stores just made waits for them (a failed store forwarding,
/// ≈ 15 % of a prediction's time).
#[inline(always)]
fn held_at<'h>(model: &Model, held: &'h mut Option<Held>, op: &Operating) -> &'h Held {
    let same = match held {
        Some(h) => (h.key[0] == op.load_n.to_bits()) & (h.key[1] == op.speed_mps.to_bits()) & (h.key[2] == op.wetness.to_bits()),
        None => false,
    };
    if !same {
        let points = model.points(op.load_n, op.speed_mps, op.wetness);
        let curve = if model.effects_on() { Curve::new(points.sanitized()) } else { Curve::new(points) };
        let key = [op.load_n.to_bits(), op.speed_mps.to_bits(), op.wetness.to_bits()];
        *held = Some(Held { key, points, curve });
    }
    held.as_ref().expect("held just above")
}

/// The table slot of a (step, speed) key: the top bits of a multiplicative hash.
#[inline(always)]
fn slot_of(key: (u64, u64)) -> usize {
    let mixed = (key.0 ^ key.1.rotate_left(29)).wrapping_mul(0x9E37_79B9_7F4A_7C15);
    (mixed >> (64 - DECAY_SLOTS.trailing_zeros())) as usize
}
