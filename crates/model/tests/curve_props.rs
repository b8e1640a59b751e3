//! Properties of the QUALITYRAIL curve for arbitrary valid point sets.

use proptest::prelude::*;
use qualityrail_model::curve::{Curve, DefiningPoints};

/// Valid point sets: x1 ∈ (0, 1), y1 > 0, y2 > 0 with a real tangent point (R ∈ [0, 1]).
fn valid_points() -> impl Strategy<Value = DefiningPoints> {
    (0.02f64..0.9, 0.05f64..2.0, 0.0f64..=1.0).prop_filter_map("no positive y2 range", |(x1, y1, t)| {
        // R ∈ [0, 1] ⇔ y1·(2·x1 − 1)/x1² ≤ y2 ≤ 2·y1/x1.
        let lo = (y1 * (2.0 * x1 - 1.0) / (x1 * x1)).max(1e-3);
        let hi = 2.0 * y1 / x1;
        let y2 = lo + t * (hi - lo);
        let p = DefiningPoints { x1, y1, y2 };
        p.tangent_slip().map(|_| p)
    })
}

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * (1.0 + a.abs().max(b.abs()))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    #[test]
    fn passes_through_a_and_c(p in valid_points()) {
        prop_assert_eq!(p.mu(0.0), 0.0);
        prop_assert!(close(p.mu(1.0), p.y2, 1e-12), "mu(1) = {} vs y2 = {}", p.mu(1.0), p.y2);
        prop_assert!(close(p.mu(-1.0), -p.y2, 1e-12));
    }

    #[test]
    fn peak_exactly_at_b_when_y2_equals_y1(x1 in 0.02f64..0.98, y1 in 0.05f64..2.0, s in 0.0f64..1.5) {
        let p = DefiningPoints { x1, y1, y2: y1 };
        let (mu, slope) = p.mu_and_slope(x1);
        prop_assert!(close(mu, y1, 1e-12), "mu(x1) = {mu}, y1 = {y1}");
        prop_assert!(slope.abs() <= 1e-12 * y1 / x1, "slope at x1 = {slope}");
        prop_assert!(close(p.tangent_slip().unwrap(), x1, 1e-12));
        // The straight part (flat here) sums terms of size 2·y1/x1², so its rounding grows
        // with the curvature, as in `c1_at_the_tangent_point`.
        let rounding = 8.0 * f64::EPSILON * (1.0 + 2.0 * y1 / (x1 * x1));
        prop_assert!(p.mu(s) <= y1 * (1.0 + 1e-12) + rounding, "mu({s}) = {} > y1 = {y1}", p.mu(s));
    }

    #[test]
    fn c1_at_the_tangent_point(p in valid_points()) {
        let x0 = p.tangent_slip().unwrap();
        prop_assume!(x0 > 1e-6 && x0 < 1.0 - 1e-6);
        let c = Curve::new(p);
        let eps = 1e-9;
        let (ml, sl) = c.mu_and_slope(x0 - eps);
        let (mr, sr) = c.mu_and_slope(x0 + eps);
        let curvature = 2.0 * p.y1 / (p.x1 * p.x1);
        // Rounding of the straight part grows with the curvature (terms of size 2·y1/x1²).
        let rounding = 8.0 * f64::EPSILON * (1.0 + curvature);
        prop_assert!((mr - ml).abs() <= sl.abs().max(sr.abs()) * 2.0 * eps + rounding, "value jump {}", mr - ml);
        prop_assert!((sr - sl).abs() <= curvature * 2.0 * eps + 1e-9, "slope jump {} (left {sl}, right {sr})", sr - sl);
        // The straight part really is the tangent: extrapolated back it meets p(x0).
        let p_x0 = p.y1 * (2.0 * x0 / p.x1 - x0 * x0 / (p.x1 * p.x1));
        prop_assert!((mr - sr * eps - p_x0).abs() <= rounding + 1e-15, "line misses D by {}", mr - sr * eps - p_x0);
    }

    #[test]
    fn antisymmetric_and_held_beyond_one(p in valid_points(), s in -3.0f64..3.0) {
        let (m, d) = p.mu_and_slope(s);
        let (mn, dn) = p.mu_and_slope(-s);
        prop_assert_eq!(m, -mn);
        prop_assert_eq!(d, dn);
        if s.abs() > 1.0 {
            prop_assert_eq!(d, 0.0);
            prop_assert_eq!(m, p.mu(s.signum()));
        }
        prop_assert!(m * s >= 0.0, "sign change: mu({s}) = {m}");
    }

    #[test]
    fn slope_and_point_partials_match_finite_differences(p in valid_points(), s in -0.999f64..0.999) {
        let c = Curve::new(p);
        prop_assume!((s.abs() - c.x0).abs() > 1e-3 && s.abs() > 1e-3);
        prop_assume!(c.discriminant > 1e-4);
        let sens = c.sensitivity(s);
        let h = 1e-6;
        let (_, slope) = c.mu_and_slope(s);
        let fd = (p.mu(s + h) - p.mu(s - h)) / (2.0 * h);
        prop_assert!(close(slope, fd, 1e-6), "slope {slope} vs fd {fd}");
        let fd2 = (p.mu_and_slope(s + h).1 - p.mu_and_slope(s - h).1) / (2.0 * h);
        prop_assert!((sens.slope_ds - fd2).abs() <= 1e-5 * (1.0 + fd2.abs()), "d2 {} vs {fd2}", sens.slope_ds);
        // Near R = 0 the tangent point x0 = 1 − √R bends sharply with the points, so their
        // step shrinks with R: with h alone a point set at R = 3·10⁻⁴ moved R by 5 % and
        // the central difference of x0 was off by 2·10⁻⁴ (a regression case).
        let hp = h * (100.0 * c.discriminant).min(1.0);
        for i in 0..3 {
            let shift = |d: f64| {
                let mut q = p;
                match i { 0 => q.x1 += d, 1 => q.y1 += d, _ => q.y2 += d }
                Curve::new(q)
            };
            let (cp, cm) = (shift(hp), shift(-hp));
            let fd_mu = (cp.mu_and_slope(s).0 - cm.mu_and_slope(s).0) / (2.0 * hp);
            let fd_slope = (cp.mu_and_slope(s).1 - cm.mu_and_slope(s).1) / (2.0 * hp);
            let fd_x0 = (cp.x0 - cm.x0) / (2.0 * hp);
            let scale = 1.0 + (p.y1 + p.y2) / p.x1;
            prop_assert!((sens.mu[i] - fd_mu).abs() <= 1e-5 * scale, "dmu[{i}] {} vs {fd_mu}", sens.mu[i]);
            prop_assert!((sens.slope[i] - fd_slope).abs() <= 1e-4 * scale * scale, "dslope[{i}] {} vs {fd_slope}", sens.slope[i]);
            prop_assert!((sens.x0[i] - fd_x0).abs() <= 1e-4 * scale * (1.0 + fd_x0.abs()), "dx0[{i}] {} vs {fd_x0}", sens.x0[i]);
        }
    }

    #[test]
    fn mu_partials_are_the_sensitivitys_bit_for_bit(x1 in -0.5f64..1.5, y1 in -0.5f64..3.0, y2 in -0.5f64..20.0, s in -3.0f64..3.0) {
        // Any points the run time builds curves from (sanitized), every branch: parabola,
        // tangent, chord (R > 1), clamped R < 0, held beyond |s| = 1.
        let c = Curve::new(DefiningPoints { x1, y1, y2 }.sanitized());
        let partials = c.mu_partials();
        for s in [s, -s, 0.0, c.x0, -c.x0, 1.0, f64::NAN] {
            let (got, want) = (partials.at(s), c.sensitivity(s).mu);
            prop_assert_eq!(got.map(f64::to_bits), want.map(f64::to_bits), "at {} : {:?} vs {:?}", s, got, want);
        }
    }

    #[test]
    fn curve_constants_match_the_defining_points(p in valid_points()) {
        // Exactly: the evaluation, the validation and the effects use the same x0.
        let c = Curve::new(p);
        prop_assert_eq!(c.discriminant, p.discriminant());
        prop_assert_eq!(Some(c.x0), p.tangent_slip());
    }

    #[test]
    fn never_nan_for_any_finite_points(x1 in -2.0f64..3.0, y1 in -1.0f64..5.0, y2 in -1.0f64..50.0, s in -3.0f64..3.0) {
        let p = DefiningPoints { x1, y1, y2 };
        let (m, d) = p.mu_and_slope(s);
        prop_assert!(m.is_finite() && d.is_finite(), "mu {m}, slope {d}");
        let c = Curve::new(p.sanitized());
        prop_assert!((0.0..=1.0).contains(&c.x0));
        let sens = c.sensitivity(s);
        prop_assert!(sens.mu.iter().chain(&sens.slope).all(|v| v.is_finite()));
    }
}

#[test]
fn tangent_slip_rejects_invalid_points() {
    let ok = DefiningPoints { x1: 0.15, y1: 0.6, y2: 0.65 };
    assert!(ok.tangent_slip().is_some());
    for bad in [
        DefiningPoints { x1: 0.0, ..ok },
        DefiningPoints { x1: 1.0, ..ok },
        DefiningPoints { y1: 0.0, ..ok },
        DefiningPoints { y2: 0.0, ..ok },
        DefiningPoints { y2: 9.0, ..ok },                       // R > 1: x0 < 0
        DefiningPoints { x1: 0.8, y1: 0.6, y2: 0.1 },           // R < 0
        DefiningPoints { x1: f64::NAN, ..ok },
    ] {
        assert_eq!(bad.tangent_slip(), None, "{bad:?}");
    }
}

#[test]
fn dry_rises_and_wet_falls_after_the_tangent_point() {
    let dry = DefiningPoints { x1: 0.15, y1: 0.6, y2: 0.65 };
    let wet = DefiningPoints { x1: 0.12, y1: 0.4, y2: 0.3 };
    assert!(dry.tangent_slip().unwrap() < dry.x1);
    assert!(wet.tangent_slip().unwrap() > wet.x1);
}

#[test]
fn clamped_discriminant_stays_continuous() {
    // R > 1: the chord μ = y2·s.
    let p = DefiningPoints { x1: 0.15, y1: 0.6, y2: 9.0 };
    assert!((p.mu(0.5) - 4.5).abs() < 1e-12);
    assert_eq!(p.mu(0.0), 0.0);
    // R < 0: the parabola alone, continuous and finite up to |s| = 1 and held beyond.
    let q = DefiningPoints { x1: 0.8, y1: 0.6, y2: 0.1 };
    let p1 = 0.6 * (2.0 / 0.8 - 1.0 / 0.64);
    assert!((q.mu(1.0) - p1).abs() < 1e-12);
    assert_eq!(q.mu(2.0), q.mu(1.0));
}
