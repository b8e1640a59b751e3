//! The applied wheel torque (or, on a slip-prescribed rig, the prescribed slip) of one
//! run: a sequence of brakings (or drivings), each with the phases free rolling, ramp,
//! hold, release, free rolling. The ramp has a [`RampShape`] (linear on today's rig).

use super::measurement::RampShape;

/// Durations of the phases of one braking (s).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Phases {
    /// Free rolling before the ramp (s).
    pub free_s: f64,
    /// Nominal torque ramp from 0 to the maximum (s); scaled per repeat and per braking.
    pub ramp_s: f64,
    /// Hold at the maximum torque, i.e. at lock (s).
    pub hold_s: f64,
    /// Torque release from the maximum to 0 (s).
    pub release_s: f64,
    /// Free rolling after the release (s).
    pub after_s: f64,
}

impl Default for Phases {
    /// 0.8 s free rolling, 2.5 s ramp, 0.8 s hold, 0.3 s release, 0.8 s free rolling.
    fn default() -> Self {
        Phases {
            free_s: 0.8,
            ramp_s: 2.5,
            hold_s: 0.8,
            release_s: 0.3,
            after_s: 0.8,
        }
    }
}

/// One braking (or driving) of a run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Braking {
    /// Start time within the run (s).
    pub start_s: f64,
    /// Phase durations (s), with this braking's ramp duration.
    pub phases: Phases,
    /// Largest applied torque magnitude (N·m).
    pub torque_max_nm: f64,
    /// Shape of the ramp from 0 to the maximum.
    pub shape: RampShape,
}

impl Braking {
    /// Total duration (s).
    pub fn duration_s(&self) -> f64 {
        let p = &self.phases;
        p.free_s + p.ramp_s + p.hold_s + p.release_s + p.after_s
    }

    /// Torque magnitude (N·m) at run time `t_s` (s); 0 outside this braking.
    pub fn torque_nm(&self, t_s: f64) -> f64 {
        let p = &self.phases;
        let mut t = t_s - self.start_s - p.free_s;
        if t < 0.0 {
            return 0.0;
        }
        if t < p.ramp_s {
            return match self.shape {
                // Today's expression, kept for bit-identical campaigns.
                RampShape::Linear => self.torque_max_nm * t / p.ramp_s,
                shape => self.torque_max_nm * shape.fraction(t / p.ramp_s),
            };
        }
        t -= p.ramp_s;
        if t < p.hold_s {
            return self.torque_max_nm;
        }
        t -= p.hold_s;
        if t < p.release_s {
            return self.torque_max_nm * (1.0 - t / p.release_s);
        }
        0.0
    }
}

impl Braking {
    /// The programme's fraction of its maximum (1, 0–1) at run time `t_s` (s): the ramp's
    /// shape, 1 while holding, falling linearly over the release; 0 outside this braking.
    /// On a slip-prescribed rig the slip is ∓ this fraction (−1 = lock).
    pub fn fraction(&self, t_s: f64) -> f64 {
        let p = &self.phases;
        let mut t = t_s - self.start_s - p.free_s;
        if t < 0.0 {
            return 0.0;
        }
        if t < p.ramp_s {
            return self.shape.fraction(t / p.ramp_s);
        }
        t -= p.ramp_s;
        if t < p.hold_s {
            return 1.0;
        }
        t -= p.hold_s;
        if t < p.release_s {
            return 1.0 - t / p.release_s;
        }
        0.0
    }
}

/// The torque programme of one run: consecutive brakings.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Schedule {
    /// The brakings in time order, back to back.
    pub brakings: Vec<Braking>,
}

impl Schedule {
    /// Total duration (s).
    pub fn duration_s(&self) -> f64 {
        self.brakings
            .last()
            .map_or(0.0, |b| b.start_s + b.duration_s())
    }

    /// Torque magnitude (N·m) at run time `t_s` (s).
    pub fn torque_nm(&self, t_s: f64) -> f64 {
        self.brakings
            .iter()
            .find(|b| t_s < b.start_s + b.duration_s())
            .map_or(0.0, |b| b.torque_nm(t_s))
    }

    /// The programme's fraction of its maximum (1, 0–1) at run time `t_s` (s).
    pub fn fraction(&self, t_s: f64) -> f64 {
        self.brakings
            .iter()
            .find(|b| t_s < b.start_s + b.duration_s())
            .map_or(0.0, |b| b.fraction(t_s))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn phases_in_order() {
        let b = Braking {
            start_s: 1.0,
            phases: Phases::default(),
            torque_max_nm: 100.0,
            shape: RampShape::Linear,
        };
        assert_eq!(b.torque_nm(1.5), 0.0);
        assert!((b.torque_nm(1.8 + 1.25) - 50.0).abs() < 1e-9);
        assert_eq!(b.torque_nm(1.8 + 2.5 + 0.4), 100.0);
        assert!((b.torque_nm(1.8 + 2.5 + 0.8 + 0.15) - 50.0).abs() < 1e-9);
        assert_eq!(b.torque_nm(1.8 + 2.5 + 0.8 + 0.3 + 0.1), 0.0);
        assert!((b.duration_s() - 5.2).abs() < 1e-12);
        assert!((b.fraction(1.8 + 1.25) - 0.5).abs() < 1e-12);
        assert_eq!(b.fraction(1.8 + 2.5 + 0.4), 1.0);
    }

    #[test]
    fn ramp_shapes_change_the_ramp_only() {
        let at = |shape| {
            let b = Braking {
                start_s: 0.0,
                phases: Phases::default(),
                torque_max_nm: 100.0,
                shape,
            };
            (
                b.torque_nm(0.8 + 0.625),
                b.torque_nm(0.8 + 2.5 + 0.4),
                b.torque_nm(0.8 + 2.5 + 0.8 + 0.15),
            )
        };
        let (lin, cvx, ccv, s) = (
            at(RampShape::Linear),
            at(RampShape::Convex),
            at(RampShape::Concave),
            at(RampShape::SCurve),
        );
        assert!((lin.0 - 25.0).abs() < 1e-9 && (cvx.0 - 6.25).abs() < 1e-9);
        assert!((ccv.0 - 50.0).abs() < 1e-9 && (s.0 - 15.625).abs() < 1e-9);
        for x in [cvx, ccv, s] {
            assert_eq!((x.1, x.2), (lin.1, lin.2), "hold and release unchanged");
        }
    }
}
