//! Every rejection rule of the parameter file names the file, the line and the field.

use qualityrail_model::params::{Params, DEFAULT_TOML};
use qualityrail_model::Model;

const FILE: &str = "data/x.toml";

/// The default file with `from` (which must occur exactly once) replaced by `to`.
fn edited(from: &str, to: &str) -> String {
    assert_eq!(DEFAULT_TOML.matches(from).count(), 1, "`{from}` must occur once in default.toml");
    DEFAULT_TOML.replacen(from, to, 1)
}

/// 1-based line of the first line starting with `needle` at or after the first line
/// starting with `after` in `text`.
fn line_of(text: &str, after: &str, needle: &str) -> usize {
    let start = text.find(&format!("\n{after}")).expect("anchor present") + 1;
    let pos = if text[start..].starts_with(needle) {
        start
    } else {
        start + text[start..].find(&format!("\n{needle}")).expect("needle present") + 1
    };
    text[..pos].matches('\n').count() + 1
}

/// Loads `text`, expects an error and returns its message.
fn rejected(text: &str) -> String {
    match Params::from_toml_str(text, FILE) {
        Ok(_) => panic!("accepted:\n{text}"),
        Err(e) => e.to_string(),
    }
}

/// Asserts the error for `text` starts with `data/x.toml:<line>: <head>` and contains `part`.
fn check(text: &str, line: usize, head: &str, part: &str) {
    let msg = rejected(text);
    let prefix = format!("{FILE}:{line}: {head}");
    assert!(msg.starts_with(&prefix), "expected prefix `{prefix}`, got `{msg}`");
    assert!(msg.contains(part), "expected `{part}` in `{msg}`");
}

#[test]
fn default_file_is_accepted() {
    Params::from_toml_str(DEFAULT_TOML, FILE).unwrap();
}

#[test]
fn x1_outside_unit_interval() {
    let t = edited("at_reference = 0.15", "at_reference = 1.2");
    check(&t, line_of(&t, "[dry.x1]", "at_reference"), "dry.x1.at_reference = 1.2: ", "must be in (0, 1)");
    let t = edited("at_reference = 0.12", "at_reference = 0");
    check(&t, line_of(&t, "[wet.x1]", "at_reference"), "wet.x1.at_reference = 0: ", "must be in (0, 1)");
    let t = edited("at_reference = 0.15", "at_reference = 15");
    check(&t, line_of(&t, "[dry.x1]", "at_reference"), "dry.x1.at_reference = 15: ", "not a percentage");
}

#[test]
fn x1_reaching_one_within_the_validity_ranges() {
    let t = edited("at_reference = 0.15\nload = [0.10]", "at_reference = 0.9\nload = [0.5]");
    check(&t, line_of(&t, "[dry.x1]", "at_reference"), "dry.x1 = ", "must stay < 1");
}

#[test]
fn y1_not_positive() {
    let t = edited("at_reference = 0.40", "at_reference = 0.0");
    check(&t, line_of(&t, "[wet.y1]", "at_reference"), "wet.y1.at_reference = 0: ", "must be > 0");
}

#[test]
fn y2_not_positive() {
    let t = edited("at_reference = 0.65", "at_reference = -0.1");
    check(&t, line_of(&t, "[dry.y2]", "at_reference"), "dry.y2.at_reference = -0.1: ", "must be > 0");
}

#[test]
fn friction_given_as_a_force() {
    let t = edited("at_reference = 0.60", "at_reference = 15300.0");
    check(&t, line_of(&t, "[dry.y1]", "at_reference"), "dry.y1.at_reference = 15300: ", "implausible friction coefficient");
}

#[test]
fn factor_that_changes_sign_within_the_range() {
    let t = edited("load = [-0.05]\nspeed = [-0.15]", "load = [-0.05]\nspeed = [-1.0]");
    check(&t, line_of(&t, "[wet.y2]", "speed"), "wet.y2.speed = [-1]: ", "<= 0 within the validity range");
}

#[test]
fn no_tangent_point_at_the_reference() {
    // y2 > 2·y1/x1 = 8: the line through C cannot touch the parabola at x0 ≥ 0.
    let t = edited("at_reference = 0.65", "at_reference = 4.5\n");
    let t = t.replacen("at_reference = 0.15", "at_reference = 0.3", 1);
    check(&t, line_of(&t, "[dry.y2]", "at_reference"), "dry.y2.at_reference = 4.5: ", "no real tangent point");
    // Discriminant < 0: x1 > 0.5 with a low locked-wheel friction.
    let t = edited("at_reference = 0.12\nload = [0.05]", "at_reference = 0.8\nload = [0.0]");
    check(&t, line_of(&t, "[wet.x1]", "at_reference"), "wet.x1.at_reference = 0.8: ", "discriminant");
}

#[test]
fn no_tangent_point_only_at_the_edge_of_the_validity_ranges() {
    // Fine at the reference load (2.3 < 2·y1/x1 = 2.4) but not at 35 kN.
    let t = edited("at_reference = 0.15\nload = [0.10]", "at_reference = 0.5\nload = [0.10]");
    let t = t.replacen("at_reference = 0.65\nload = [-0.05]\nspeed = [-0.03]", "at_reference = 2.3\nload = [0.3]\nspeed = [0.0]", 1);
    let t = t.replacen("at_reference = 0.60\nload = [-0.06, 0.02]\nspeed = [-0.02]", "at_reference = 0.60\nload = [0.0]\nspeed = [0.0]", 1);
    let reference = Params::from_toml_str(&t.replace("[0.3]", "[0.0]"), FILE);
    assert!(reference.is_ok(), "{reference:?}");
    check(&t, line_of(&t, "[dry.y2]", "at_reference"), "dry.y2.at_reference = 2.3: ", "no real tangent point at load_N = ");
    assert!(!rejected(&t).contains("load_N = 25500,"));
}

#[test]
fn force_not_monotone_in_load() {
    let t = edited("load = [-0.06, 0.02]", "load = [-1.5]");
    check(&t, line_of(&t, "[dry.y1]", "load"), "dry.y1.load = [-1.5]: ", "not monotone in load");
}

#[test]
fn unknown_key_with_a_unit_hint() {
    let t = edited("load_N = 25500.0", "load_kN = 25.5");
    check(&t, line_of(&t, "[reference]", "load_kN"), "reference.load_kN: unknown key", "use `load_N`");
    let t = edited("speed_mps = 2.3333", "speed_kmh = 8.4");
    check(&t, line_of(&t, "[reference]", "speed_kmh"), "reference.speed_kmh: unknown key", "metres per second");
    let t = edited("relaxation_length_m = 0.0", "relaxation_length_mm = 0.0");
    check(&t, line_of(&t, "[dynamics]", "relaxation"), "dynamics.relaxation_length_mm: unknown key", "use `relaxation_length_m`");
}

#[test]
fn unknown_key_misspelt_or_foreign() {
    let t = edited("peak_slip = 1.0", "peak_slipp = 1.0");
    check(&t, line_of(&t, "[scaling]", "peak_slipp"), "scaling.peak_slipp: unknown key", "did you mean `peak_slip`");
    let t = edited("[wet.y2]\n", "[wet.y2]\ncolour = 1\n");
    check(&t, line_of(&t, "[wet.y2]", "colour"), "wet.y2.colour: unknown key", "expected one of `at_reference`");
    let t = format!("{DEFAULT_TOML}\n[thermal]\nenabled = true\n");
    check(&t, line_of(&t, "[thermal]", "[thermal]"), "thermal: unknown key", "");
}

#[test]
fn wrong_factor_length() {
    let t = edited("load = [0.10]", "load = [0.10, 0.2, 0.3]");
    check(&t, line_of(&t, "[dry.x1]", "load"), "dry.x1.load: ", "must be 1 ([c1], linear) or 2");
    let t = edited("speed = [-0.15]", "speed = []");
    check(&t, line_of(&t, "[wet.y2]", "speed"), "wet.y2.speed: ", "factor has 0 coefficients");
}

#[test]
fn non_finite_values() {
    let t = edited("at_reference = 0.30", "at_reference = nan");
    check(&t, line_of(&t, "[wet.y2]", "at_reference"), "wet.y2.at_reference = NaN: ", "must be a finite number");
    let t = edited("load = [-0.06, 0.02]", "load = [-0.06, inf]");
    check(&t, line_of(&t, "[dry.y1]", "load"), "dry.y1.load_c2 = inf: ", "must be a finite number");
}

#[test]
fn validity_min_not_below_max() {
    let t = edited("load_min_N = 15000.0", "load_min_N = 35000.0");
    check(&t, line_of(&t, "[validity]", "load_min_N"), "validity.load_min_N = 35000: ", "must be < validity.load_max_N = 35000");
    let t = edited("speed_min_mps = 0.5", "speed_min_mps = 6.0");
    check(&t, line_of(&t, "[validity]", "speed_min_mps"), "validity.speed_min_mps = 6: ", "must be < validity.speed_max_mps");
}

#[test]
fn magnitudes_that_signal_wrong_units() {
    let t = edited("load_N = 25500.0", "load_N = 25.5");
    check(&t, line_of(&t, "[reference]", "load_N"), "reference.load_N = 25.5: ", "looks like kN");
    let t = edited("load_max_N = 35000.0", "load_max_N = 35.0");
    check(&t, line_of(&t, "[validity]", "load_max_N"), "validity.load_max_N = 35: ", "looks like kN");
    let t = edited("speed_max_mps = 5.0", "speed_max_mps = 60.0");
    check(&t, line_of(&t, "[validity]", "speed_max_mps"), "validity.speed_max_mps = 60: ", "looks like km/h");
    // 8.4 km/h written as m/s falls outside the m/s validity range.
    let t = edited("speed_mps = 2.3333", "speed_mps = 8.4");
    check(&t, line_of(&t, "[reference]", "speed_mps"), "reference.speed_mps = 8.4: ", "must lie in the validity range");
    let t = edited("relaxation_length_m = 0.0", "relaxation_length_m = 250.0");
    check(&t, line_of(&t, "[dynamics]", "relaxation_length_m"), "dynamics.relaxation_length_m = 250: ", "looks like mm or cm");
}

#[test]
fn negative_relaxation_length() {
    let t = edited("relaxation_length_m = 0.0", "relaxation_length_m = -0.1");
    check(&t, line_of(&t, "[dynamics]", "relaxation_length_m"), "dynamics.relaxation_length_m = -0.1: ", "must be >= 0");
}

#[test]
fn scaling_factors_not_positive() {
    for (key, value) in [("peak_friction", "0.0"), ("locked_friction", "-1.0"), ("peak_slip", "0")] {
        let t = edited(&format!("{key} = 1.0"), &format!("{key} = {value}"));
        let shown: f64 = value.parse().unwrap();
        check(&t, line_of(&t, "[scaling]", key), &format!("scaling.{key} = {shown}: "), "must be > 0");
    }
}

#[test]
fn missing_key_and_syntax_error() {
    let t = edited("speed_mps = 2.3333\n", "");
    check(&t, line_of(&t, "[reference]", "[reference]"), "reference.speed_mps: ", "missing key");
    let t = edited("[dry.x1]\n", "[dry.x1\n");
    check(&t, line_of(&t, "[dry.x1", "[dry.x1"), "", "invalid table header");
    let t = edited("speed = [0.0]\n\n[dry.y1]", "speed = \"fast\"\n\n[dry.y1]");
    check(&t, line_of(&t, "[dry.x1]", "speed ="), "dry.x1.speed: ", "invalid type");
}

#[test]
fn missing_file_names_the_path() {
    let e = Params::from_file(std::path::Path::new("/nonexistent/qr.toml")).unwrap_err();
    assert!(e.to_string().starts_with("/nonexistent/qr.toml: cannot read file"), "{e}");
}

#[test]
fn in_memory_validation_names_the_field_without_a_line() {
    let mut p = Params::default_tyre();
    p.dry.x1.at_reference = 1.2;
    let e = p.validate().unwrap_err();
    assert_eq!(e.to_string(), "parameters: dry.x1.at_reference = 1.2: must be in (0, 1)");
    assert_eq!(e.field, "dry.x1.at_reference");
    assert!(Model::new(p).is_err());
}

#[test]
fn inline_tables_and_dotted_keys_are_located_too() {
    let t = edited(
        "[dry.x1]\n# Peak slip x1 at reference (1): 15 %. Moves slightly outwards with load.\nat_reference = 0.15\nload = [0.10]\nspeed = [0.0]\n",
        "[dry]\nx1 = { at_reference = 1.5, load = [0.1] }\n",
    );
    check(&t, line_of(&t, "[dry]", "x1 ="), "dry.x1.at_reference = 1.5: ", "must be in (0, 1)");
}

/// The declared physical bounds (`Coefficient::min`/`max`, the FMU's min/max) never
/// refuse a set the validation accepts: the shipped sets lie within them, and a value
/// just outside any bound makes the default set invalid.
#[test]
fn declared_bounds_are_implied_by_the_validation() {
    use qualityrail_model::params::COEFFICIENTS;
    let mut sets = vec![("default".to_string(), Params::default_tyre())];
    for entry in std::fs::read_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/../../data")).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "toml") {
            if let Ok(p) = Params::from_file(&path) {
                sets.push((path.display().to_string(), p));
            }
        }
    }
    assert!(sets.len() >= 2, "data/default.toml is read besides the built-in set");
    let mut bounded = 0;
    for c in COEFFICIENTS {
        for (name, p) in &sets {
            let v = (c.get)(p);
            assert!(c.min.is_none_or(|lo| v >= lo) && c.max.is_none_or(|hi| v <= hi), "{name}: {} = {v} outside [{:?}, {:?}]", c.name, c.min, c.max);
        }
        for (bound, outside) in [(c.min, c.min.map(|lo| lo - 0.01 - 0.01 * lo.abs())), (c.max, c.max.map(|hi| hi + 0.01 + 0.01 * hi.abs()))] {
            let (Some(_), Some(outside)) = (bound, outside) else { continue };
            bounded += 1;
            let mut p = Params::default_tyre();
            (c.set)(&mut p, outside);
            let e = p.validate().expect_err(&format!("{} = {outside} is outside its declared bound and must be invalid", c.name));
            assert!(!e.to_string().is_empty());
        }
    }
    assert!(bounded >= 25, "{bounded} bounds declared");
}
