//! Effect families: the default forms reproduce the rig from before the families bit for
//! bit (fingerprints recorded from commit b0e37b9), and each form does what its
//! documentation says.

use qualityrail_campaign::effects::{Effect, Effects};
use qualityrail_campaign::rig::{simulate, Profile, RigConfig, ScenarioSpec};
use qualityrail_campaign::Campaign;
use qualityrail_model::Params;

fn truth() -> Params {
    Params::default_tyre()
}

/// FNV-1a over the bits of every value of every column.
fn fingerprint(c: &Campaign) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for r in &c.runs {
        for col in [
            &r.time_s,
            &r.slip,
            &r.load_n,
            &r.speed_mps,
            &r.wetness,
            &r.force_n,
        ] {
            for v in col.iter() {
                for b in v.to_bits().to_le_bytes() {
                    h = (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3);
                }
            }
        }
    }
    h
}

fn specs() -> [ScenarioSpec; 2] {
    [
        ScenarioSpec::new(25_500.0, 8.4, 0.0, false),
        ScenarioSpec::new(23_000.0, 5.0, 1.0, true),
    ]
}

/// Each effect alone at level 1, and all together on the harsh profile, with drive runs.
fn default_form_fingerprints() -> Vec<u64> {
    let mut out = Vec::new();
    for e in Effect::ALL {
        let mut fx = Effects::default();
        fx.set(e, 1.0);
        let config = RigConfig {
            repeats: 1,
            drive: true,
            effects: fx,
            seed: 11,
            ..RigConfig::default()
        };
        out.push(fingerprint(&simulate(&truth(), &config, &specs()).unwrap()));
    }
    let mut fx = Effects::default();
    for e in Effect::ALL {
        fx.set(e, 0.7);
    }
    let config = RigConfig {
        repeats: 1,
        drive: true,
        effects: fx,
        seed: 5,
        ..Profile::harsh().apply(RigConfig::default())
    };
    out.push(fingerprint(&simulate(&truth(), &config, &specs()).unwrap()));
    out
}

#[test]
fn default_forms_are_the_previous_rig_bit_for_bit() {
    let got = default_form_fingerprints();
    let want: [u64; 8] = [
        0xa810777976e6dd30,
        0x235a808c634bd22b,
        0xcbf280c90b2eaa8a,
        0x0c57347a212eae24,
        0xa8ddfdc00e581c6f,
        0x4d8c6152d7ce29c1,
        0x607e4acfdb8aafc7,
        0x1d75c883b82b9563,
    ];
    assert_eq!(got, want);
}
