//! The QUALITYRAIL friction curve μ(s) for one set of defining points.
//!
//! For 0 ≤ s ≤ x0 the curve is the parabola with vertex at B(x1, y1),
//! `p(s) = y1·(2s/x1 − s²/x1²)`; for x0 < s ≤ 1 it is the straight line through
//! C(1, y2) that touches the parabola at D(x0, p(x0)), so the curve is C¹ at D.
//! The tangent slip is `x0 = 1 − √R` with the discriminant
//! `R = (1 − x1)² + (y2 − y1)·x1²/y1`. The curve is odd in s and holds its
//! value at |s| = 1 for |s| > 1 (slope 0 there).
//!
//! Runtime robustness: R is clamped into [0, 1], so x0 ∈ [0, 1] and no NaN is
//! produced for finite points. R > 1 (y2 > 2·y1/x1) degenerates to the chord
//! μ = y2·s through A and C; R < 0 degenerates to the parabola alone on [0, 1].

/// Smallest peak slip used at run time (1); points are clamped to it.
pub const X1_MIN: f64 = 1e-6;
/// Largest peak slip used at run time (1); points are clamped to it.
pub const X1_MAX: f64 = 1.0 - 1e-6;
/// Smallest peak friction coefficient used at run time (1).
pub const Y1_MIN: f64 = 1e-12;

/// The defining points of the curve: peak B(x1, y1) and locked wheel C(1, y2).
///
/// Slips are fractions (1), y values friction coefficients (force / vertical load, 1).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct DefiningPoints {
    /// Slip at the peak B (1), in (0, 1).
    pub x1: f64,
    /// Friction coefficient at the peak B (1), > 0.
    pub y1: f64,
    /// Friction coefficient of the locked wheel, at |s| = 1 (1), > 0.
    pub y2: f64,
}

impl DefiningPoints {
    /// The discriminant `R = (1 − x1)² + (y2 − y1)·x1²/y1` (1); the tangent slip is
    /// `1 − √R`, real and in [0, 1] for R ∈ [0, 1]. Evaluated as the equal
    /// `1 − 2·x1 + y2·x1²/y1`, which takes fewer operations and is as accurate.
    #[inline]
    pub fn discriminant(&self) -> f64 {
        (1.0 - 2.0 * self.x1) + self.y2 * (self.x1 * self.x1) / self.y1
    }

    /// The tangent slip x0 (1): where the straight line through C touches the parabola.
    ///
    /// `None` if the points are invalid (x1 ∉ (0,1), y1 ≤ 0, y2 ≤ 0, non-finite) or if
    /// there is no real tangent point in [0, 1] (R < 0 or R > 1). x0 = 1 (R = 0
    /// exactly) is the degenerate case where the parabola itself reaches C.
    #[inline]
    pub fn tangent_slip(&self) -> Option<f64> {
        let valid = self.x1 > 0.0 && self.x1 < 1.0 && self.y1 > 0.0 && self.y2 > 0.0;
        let r = self.discriminant();
        if valid && r.is_finite() && (0.0..=1.0).contains(&r) {
            Some(1.0 - r.sqrt())
        } else {
            None
        }
    }

    /// The points clamped into the run-time safe range: x1 ∈ [X1_MIN, X1_MAX],
    /// y1 ≥ Y1_MIN, y2 ≥ 0 (NaN maps to the lower bound, which `f64::clamp` would not do).
    #[inline]
    #[allow(clippy::manual_clamp)]
    pub fn sanitized(&self) -> DefiningPoints {
        DefiningPoints {
            x1: self.x1.max(X1_MIN).min(X1_MAX),
            y1: self.y1.max(Y1_MIN),
            y2: self.y2.max(0.0),
        }
    }

    /// Friction coefficient μ(s) (1) at slip s (1). Odd in s; holds for |s| > 1.
    pub fn mu(&self, s: f64) -> f64 {
        self.mu_and_slope(s).0
    }

    /// μ(s) (1) and its slope dμ/ds (1) at slip s (1). The slope is even in s and
    /// 0 for |s| > 1. Invalid points are first [`sanitized`](Self::sanitized).
    #[inline]
    pub fn mu_and_slope(&self, s: f64) -> (f64, f64) {
        Curve::new(self.sanitized()).mu_and_slope(s)
    }
}

/// The curve of one point set with its per-point constants precomputed, for
/// evaluating several slips or partial derivatives cheaply.
///
/// Build it from valid (or [sanitized](DefiningPoints::sanitized)) points; then all
/// results are finite for finite slips.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Curve {
    /// The defining points (1).
    pub points: DefiningPoints,
    /// The unclamped discriminant R (1).
    pub discriminant: f64,
    /// The tangent slip x0 = 1 − √clamp(R, 0, 1) (1), in [0, 1].
    pub x0: f64,
    /// √max(R, 0) (1); the tangent point is at 1 − root.
    root: f64,
    /// 2·y1/x1² (1): minus the parabola's second derivative.
    two_a: f64,
    /// 2·y1·(x1 − 1)/x1² (1): the tangent's slope is `c + two_a·root`.
    c: f64,
    /// R > 1: no tangent point with x0 ≥ 0; the straight part is the chord μ = y2·s.
    chord: bool,
}

/// Partial derivatives of the curve at one slip with respect to the defining points.
///
/// Arrays are indexed [x1, y1, y2].
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct CurveSensitivity {
    /// ∂μ/∂(x1, y1, y2) (1).
    pub mu: [f64; 3],
    /// ∂(dμ/ds)/∂(x1, y1, y2) (1).
    pub slope: [f64; 3],
    /// d²μ/ds² (1).
    pub slope_ds: f64,
    /// ∂x0/∂(x1, y1, y2) (1).
    pub x0: [f64; 3],
}

impl Curve {
    /// Precomputes the constants of the curve through `points` (expected valid).
    #[inline(always)]
    pub fn new(points: DefiningPoints) -> Curve {
        let DefiningPoints { x1, y1, .. } = points;
        // The same R as `DefiningPoints::discriminant`, so that x0 equals `tangent_slip`
        // exactly; the two divisions are independent of each other.
        let r = points.discriminant();
        let two_a = 2.0 * y1 / (x1 * x1);
        let root = r.max(0.0).sqrt();
        Curve {
            points,
            discriminant: r,
            x0: (1.0 - root).max(0.0),
            root,
            two_a,
            c: two_a * (x1 - 1.0),
            chord: r > 1.0,
        }
    }

    /// Slope of the straight part (1): the tangent's p'(x0) = 2·y1·(x1 − x0)/x1², or y2
    /// for the chord.
    #[inline]
    pub fn line_slope(&self) -> f64 {
        if self.chord {
            self.points.y2
        } else {
            self.c + self.two_a * self.root
        }
    }

    /// μ(s) (1) and dμ/ds (1) at slip s (1); odd/even in s, holding for |s| > 1.
    #[inline(always)]
    pub fn mu_and_slope(&self, s: f64) -> (f64, f64) {
        let DefiningPoints { x1, y2, .. } = self.points;
        let abs = s.abs();
        let t = abs.min(1.0);
        // Branches rather than selects, so that only the part taken is computed; along
        // a simulated run the part changes rarely and the branch is well predicted.
        let (m, slope) = if self.root <= 1.0 - t {
            // The parabola, for t ≤ x0 = 1 − root (never for the chord, where root > 1).
            (0.5 * self.two_a * t * (2.0 * x1 - t), self.two_a * (x1 - t))
        } else if self.chord {
            (y2 * t, y2)
        } else {
            // The tangent y2 + k·(t − 1) with k = c + two_a·root, grouped so that only
            // one multiply-add waits for the square root.
            let tm1 = t - 1.0;
            let m = (y2 + self.c * tm1) + (self.two_a * tm1) * self.root;
            (m, self.c + self.two_a * self.root)
        };
        let slope = if abs > 1.0 { 0.0 } else { slope };
        // m ≥ 0 for valid points; copysign makes the curve exactly odd.
        (m.copysign(s), slope)
    }

    /// The per-curve part of ∂μ/∂(x1, y1, y2) ([`Curve::sensitivity`]'s `mu`), for a
    /// caller that needs only those at many slips of one curve: [`MuPartials::at`] equals
    /// `self.sensitivity(s).mu` bit for bit.
    pub fn mu_partials(&self) -> MuPartials {
        let DefiningPoints { x1, y1, .. } = self.points;
        let x1_sq = x1 * x1;
        let (_, dk) = self.tangent_partials();
        MuPartials { x1, y1, x1_sq, x1_cu: x1_sq * x1, x0: self.x0, chord: self.discriminant > 1.0, dk }
    }

    /// ∂x0/∂(x1, y1, y2) (0 where R is clamped) and the tangent's slope's
    /// ∂k/∂(x1, y1, y2), k = 2·y1·(x1 − x0)/x1² (1): what [`Curve::sensitivity`] and
    /// [`Curve::mu_partials`] share.
    #[inline]
    fn tangent_partials(&self) -> ([f64; 3], [f64; 3]) {
        let DefiningPoints { x1, y1, y2 } = self.points;
        let r = self.discriminant;
        let x0 = self.x0;
        let x1_sq = x1 * x1;
        let x1_cu = x1_sq * x1;
        let dx0 = if r > 0.0 && r <= 1.0 {
            let dr = [
                -2.0 * (1.0 - x1) + 2.0 * x1 * (y2 - y1) / y1,
                -x1_sq * y2 / (y1 * y1),
                x1_sq / y1,
            ];
            let f = -0.5 / r.sqrt();
            [f * dr[0], f * dr[1], f * dr[2]]
        } else {
            [0.0; 3]
        };
        let dk_dx0 = -2.0 * y1 / x1_sq;
        let dk = [
            2.0 * y1 * (2.0 * x0 - x1) / x1_cu + dk_dx0 * dx0[0],
            2.0 * (x1 - x0) / x1_sq + dk_dx0 * dx0[1],
            dk_dx0 * dx0[2],
        ];
        (dx0, dk)
    }

    /// Partial derivatives at slip s (1) with respect to the points and to s.
    ///
    /// Analytic (chain rule through the parabola and the x0 formula). At the kinks
    /// (s = x0, |s| = 1, R at 0 or 1) the one-sided value of the branch taken is
    /// returned. Where R is clamped, x0 is constant and its partials are 0.
    pub fn sensitivity(&self, s: f64) -> CurveSensitivity {
        let DefiningPoints { x1, y1, .. } = self.points;
        let sign = if s < 0.0 { -1.0 } else { 1.0 };
        let t = s.abs();
        let held = t > 1.0;
        let t = if held { 1.0 } else { t };
        let r = self.discriminant;
        let x0 = self.x0;
        let x1_sq = x1 * x1;
        let x1_cu = x1_sq * x1;

        // ∂x0/∂(x1, y1, y2), only where R is not clamped, and the tangent's ∂k.
        let (dx0, dk) = self.tangent_partials();

        let (dmu, dslope, slope_ds) = if t <= x0 {
            let dmu = [
                2.0 * y1 * t * (t - x1) / x1_cu,
                t * (2.0 * x1 - t) / x1_sq,
                0.0,
            ];
            let dslope = [
                2.0 * y1 * (2.0 * t - x1) / x1_cu,
                2.0 * (x1 - t) / x1_sq,
                0.0,
            ];
            (dmu, dslope, -self.two_a)
        } else if r > 1.0 {
            // Chord μ = y2·s.
            ([0.0, 0.0, t], [0.0, 0.0, 1.0], 0.0)
        } else {
            // Tangent line μ = y2 + k·(t − 1), k = 2·y1·(x1 − x0)/x1².
            let dmu = [
                (t - 1.0) * dk[0],
                (t - 1.0) * dk[1],
                1.0 + (t - 1.0) * dk[2],
            ];
            (dmu, dk, 0.0)
        };
        let (dslope, slope_ds) = if held {
            ([0.0; 3], 0.0)
        } else {
            (dslope, slope_ds * sign)
        };
        CurveSensitivity {
            mu: [sign * dmu[0], sign * dmu[1], sign * dmu[2]],
            slope: dslope,
            slope_ds,
            x0: dx0,
        }
    }
}

/// The constants of one curve's ∂μ/∂(x1, y1, y2) ([`Curve::mu_partials`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MuPartials {
    x1: f64,
    y1: f64,
    x1_sq: f64,
    x1_cu: f64,
    x0: f64,
    /// R > 1: the straight part is the chord μ = y2·s.
    chord: bool,
    /// The tangent's ∂k/∂(x1, y1, y2) (1).
    dk: [f64; 3],
}

impl MuPartials {
    /// ∂μ/∂(x1, y1, y2) (1) at slip `s` (1): [`Curve::sensitivity`]'s `mu`, bit for bit.
    #[inline]
    pub fn at(&self, s: f64) -> [f64; 3] {
        let MuPartials { x1, y1, x1_sq, x1_cu, x0, chord, dk } = *self;
        let sign = if s < 0.0 { -1.0 } else { 1.0 };
        let t = s.abs();
        let t = if t > 1.0 { 1.0 } else { t };
        let dmu = if t <= x0 {
            [2.0 * y1 * t * (t - x1) / x1_cu, t * (2.0 * x1 - t) / x1_sq, 0.0]
        } else if chord {
            [0.0, 0.0, t]
        } else {
            [(t - 1.0) * dk[0], (t - 1.0) * dk[1], 1.0 + (t - 1.0) * dk[2]]
        };
        [sign * dmu[0], sign * dmu[1], sign * dmu[2]]
    }
}
