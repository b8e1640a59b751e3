//! The diagnosis evaluates its candidates and pairs in parallel (rayon): on one thread
//! and on two it gives the same diagnosis, byte for byte in its JSON.

use qualityrail_campaign::rig::{simulate, test_matrix, Profile, RigConfig};
use qualityrail_campaign::{Effect, Effects};
use qualityrail_diagnosis::{diagnose, Options};
use qualityrail_model::Params;

fn on_threads(threads: usize, campaign: &qualityrail_campaign::Campaign) -> String {
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
    let d = pool.install(|| diagnose(campaign, &Options::default(), &mut |_, _, _| {})).unwrap();
    serde_json::to_string(&d).unwrap()
}

#[test]
fn one_thread_and_two_give_the_same_diagnosis() {
    let mut effects = Effects::default();
    effects.set(Effect::Thermal, 1.0);
    effects.set(Effect::RollingResistance, 1.0);
    let config = RigConfig { repeats: 2, effects, ..Profile::realistic().apply(RigConfig::default()) };
    let campaign = simulate(&Params::default_tyre(), &config, &test_matrix()).unwrap();
    let serial = on_threads(1, &campaign);
    assert!(serial.contains("\"verdict\""));
    assert_eq!(serial, on_threads(2, &campaign));
}
