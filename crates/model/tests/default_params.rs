//! The shipped `data/default.toml` loads and has the stated dry/wet characteristics;
//! the coefficient list covers every scalar.

use qualityrail_model::params::{Params, COEFFICIENTS, DEFAULT_TOML};
use qualityrail_model::{MagicFormula, Model, Operating};

fn model() -> Model {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/default.toml");
    Model::new(Params::from_file(&path).unwrap()).unwrap()
}

const REF_LOAD: f64 = 25_500.0;
const REF_SPEED: f64 = 2.3333;

fn slips() -> impl Iterator<Item = f64> {
    (0..=1000).map(|i| i as f64 / 1000.0)
}

/// (slip, μ) at the maximum of the curve over [0, 1].
fn max_mu(m: &Model, speed: f64, wetness: f64) -> (f64, f64) {
    let p = m.points(REF_LOAD, speed, wetness);
    slips().map(|s| (s, p.mu(s))).fold((0.0, f64::MIN), |a, b| if b.1 > a.1 { b } else { a })
}

#[test]
fn file_on_disk_equals_built_in_text() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/default.toml");
    assert_eq!(std::fs::read_to_string(path).unwrap(), DEFAULT_TOML);
    assert!(DEFAULT_TOML.contains("ASSUMED values, not measured: the paper's measured parameters are not available; synthetic, for demonstration"));
}

#[test]
fn reference_and_validity_as_stated() {
    let p = model().params().clone();
    assert_eq!(p.reference.load_n, 25_500.0);
    assert!((p.reference.speed_mps - 8.4 / 3.6).abs() < 1e-3);
    assert_eq!((p.validity.load_min_n, p.validity.load_max_n), (15_000.0, 35_000.0));
    assert_eq!((p.validity.speed_min_mps, p.validity.speed_max_mps), (0.5, 5.0));
    // The 4–16.3 km/h test speeds are inside.
    assert!(p.validity.speed_min_mps <= 4.0 / 3.6 && 16.3 / 3.6 <= p.validity.speed_max_mps);
    assert_eq!(p.dynamics.relaxation_length_m, 0.0);
}

#[test]
fn dry_peak_near_0_6_at_15_percent_rising_to_lock() {
    let m = model();
    let p = m.points(REF_LOAD, REF_SPEED, 0.0);
    assert!((p.x1 - 0.15).abs() < 1e-12 && (p.y1 - 0.60).abs() < 1e-12);
    assert!((p.mu(0.15) - 0.60).abs() < 0.01, "mu(0.15) = {}", p.mu(0.15));
    assert!(p.y2 > p.y1 && (p.y2 - 0.65).abs() < 1e-12);
    assert!(p.tangent_slip().unwrap() < p.x1, "dry: x0 < x1");
    // Non-decreasing towards the locked wheel, everywhere in the validity ranges.
    for load in [15_000.0, REF_LOAD, 35_000.0] {
        for speed in [0.5, REF_SPEED, 5.0] {
            let q = m.points(load, speed, 0.0);
            assert!(q.y2 > q.y1, "dry y2 <= y1 at {load} N, {speed} m/s");
            let mut prev = 0.0;
            for s in slips() {
                let mu = q.mu(s);
                assert!(mu >= prev - 1e-12, "dry curve falls at s = {s}");
                prev = mu;
            }
        }
    }
}

#[test]
fn wet_peak_near_0_4_falling_to_lock_more_steeply_at_speed() {
    let m = model();
    let p = m.points(REF_LOAD, REF_SPEED, 1.0);
    let (s_peak, mu_peak) = max_mu(&m, REF_SPEED, 1.0);
    assert!((mu_peak - 0.40).abs() < 0.01, "wet peak {mu_peak}");
    assert!((0.10..=0.16).contains(&s_peak), "wet peak slip {s_peak}");
    assert!((p.y2 - 0.30).abs() < 1e-12 && p.y2 < p.y1);
    assert!(p.tangent_slip().unwrap() > p.x1, "wet: x0 > x1");
    let drop = |speed: f64| {
        let q = m.points(REF_LOAD, speed, 1.0);
        (max_mu(&m, speed, 1.0).1 - q.y2, q.y2)
    };
    let (slow_drop, slow_y2) = drop(0.5);
    let (fast_drop, fast_y2) = drop(5.0);
    assert!(fast_y2 < slow_y2 && fast_drop > slow_drop, "slow {slow_drop}, fast {fast_drop}");
    assert!(m.params().wet.y2.speed.c1 < 0.0);
}

#[test]
fn peak_friction_mildly_degressive_in_load() {
    let m = model();
    let y1 = |load: f64| m.points(load, REF_SPEED, 0.0).y1;
    assert!(y1(35_000.0) < y1(REF_LOAD) && y1(REF_LOAD) < y1(15_000.0));
    assert!(y1(15_000.0) / y1(35_000.0) < 1.1, "mild");
    // Force still rises with load.
    let op = Operating { slip: -0.15, load_n: 15_000.0, speed_mps: REF_SPEED, wetness: 0.0 };
    let f15 = m.steady(&op).force_n;
    let f35 = m.steady(&Operating { load_n: 35_000.0, ..op }).force_n;
    assert!(f35 < f15 && f15 < 0.0, "braking force grows in magnitude with load");
}

#[test]
fn braking_sign_convention() {
    let m = model();
    let o = m.steady(&Operating { slip: -1.0, load_n: REF_LOAD, speed_mps: REF_SPEED, wetness: 0.0 });
    assert!((o.force_n + 0.65 * REF_LOAD).abs() < 1e-6, "locked wheel braking force {}", o.force_n);
    assert!((o.mu + 0.65).abs() < 1e-12);
}

#[test]
fn toml_round_trip() {
    let p = Params::default_tyre();
    let text = p.to_toml_string();
    assert_eq!(Params::from_toml_str(&text, "round-trip").unwrap(), p);
    // A non-zero c2 on a linear factor makes it quadratic in the file.
    let mut q = p.clone();
    (qualityrail_model::coefficients::coefficient("dry.x1.load_c2").unwrap().set)(&mut q, 0.01);
    assert!(q.dry.x1.load.is_quadratic());
    let text = q.to_toml_string();
    assert!(text.contains("load = [0.1, 0.01]"), "{text}");
    assert_eq!(Params::from_toml_str(&text, "round-trip").unwrap(), q);
}

#[test]
fn coefficients_cover_every_scalar_once() {
    assert_eq!(COEFFICIENTS.len(), 57);
    let mut names: Vec<_> = COEFFICIENTS.iter().map(|c| c.name).collect();
    names.sort();
    names.dedup();
    assert_eq!(names.len(), COEFFICIENTS.len(), "duplicate names");
    let p = Params::default_tyre();
    let text = p.to_toml_string();
    for (i, c) in COEFFICIENTS.iter().enumerate() {
        assert_eq!(c.tunable, c.name.starts_with("scaling."), "{}", c.name);
        assert!(["1", "N", "m/s", "m", "s", "Hz", "s/m", "1/MJ"].contains(&c.unit), "{}", c.name);
        assert!(!c.description.is_empty());
        // Every name is a key of the file (factors as `load`/`speed` arrays).
        let key = c.name.rsplit('.').next().unwrap();
        let key = key.strip_suffix("_c1").or_else(|| key.strip_suffix("_c2")).unwrap_or(key);
        // Effect tables are written only when on (all off in the default file).
        if !c.name.starts_with("effects.") {
            assert!(text.contains(&format!("\n{key} = ")), "{} not in file", c.name);
        }
        // get/set address exactly this scalar.
        let mut q = p.clone();
        let marker = 1000.0 + i as f64;
        (c.set)(&mut q, marker);
        assert_eq!((c.get)(&q), marker);
        let changed = COEFFICIENTS.iter().filter(|d| (d.get)(&q) != (d.get)(&p)).count();
        assert_eq!(changed, 1, "{} set changed {changed} scalars", c.name);
    }
    assert_eq!(COEFFICIENTS[0].name, "reference.load_N");
    assert_eq!(COEFFICIENTS[10].name, "dry.x1.at_reference");
    assert_eq!(COEFFICIENTS[39].name, "wet.y2.speed_c2");
    assert_eq!((COEFFICIENTS[12].get)(&p), 0.0, "linear factor reads c2 = 0");
}

#[test]
fn magic_formula_default_is_plausible() {
    let mf = MagicFormula::default();
    let fz = 25_500.0;
    let peak = (1..=1000).map(|i| mf.force(i as f64 / 1000.0, fz)).fold(0.0, f64::max);
    assert!((peak / fz - 0.62).abs() < 0.02, "MF peak mu {}", peak / fz);
    assert_eq!(mf.force(0.0, fz), 0.0);
    assert_eq!(mf.force(-0.1, fz), -mf.force(0.1, fz));
    assert_eq!(mf.force(0.1, 0.0), 0.0);
    let slope = mf.force(1e-6, fz) / 1e-6 / fz;
    assert!((slope - 8.0).abs() < 0.01, "initial slope {slope}");
}
