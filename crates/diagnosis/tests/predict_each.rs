//! Predicting several models side by side along a run (`series::predict_each`, as the
//! joint fits' Jacobians do) gives each model's own prediction bit for bit.

use qualityrail_campaign::Run;
use qualityrail_diagnosis::series::{predict, predict_each};
use qualityrail_model::{Model, Params};

/// A braking at 25 kN and 3 m/s on a dry rail: free rolling, a ramp to lock and a hold,
/// sampled at uneven 2 ms steps (as a recorded time column's decimal rounding gives).
fn braking() -> Run {
    let mut run = Run::new("dry/brake1", "dry");
    for i in 0..3000 {
        let t = i as f64 * 0.002;
        run.time_s.push(t + if i % 3 == 0 { 1e-15 } else { 0.0 });
        run.slip.push(if t < 1.0 { 0.0 } else { -(t - 1.0).min(1.0) });
        run.load_n.push(25_000.0);
        run.speed_mps.push(3.0);
        run.wetness.push(0.0);
        run.force_n.push(0.0);
    }
    run
}

fn model(f: &dyn Fn(&mut Params)) -> Model {
    let mut p = Params::default_tyre();
    f(&mut p);
    Model::new(p).expect("valid test parameters")
}

#[test]
fn models_predicted_side_by_side_give_their_own_predictions() {
    let models = [
        model(&|_| {}),
        model(&|p| p.dynamics.relaxation_length_m = 0.15),
        model(&|p| p.effects.relaxation_lag.length_m = 0.05),
        model(&|p| {
            p.effects.thermal.sensitivity_per_mj = 0.5;
            p.effects.thermal.cooling_time_s = 30.0;
        }),
        model(&|p| p.effects.judder.amplitude = 0.04),
        model(&|p| {
            p.dynamics.relaxation_length_m = 0.1;
            p.effects.rolling_resistance.coefficient = 0.008;
            p.effects.relaxation_lag.length_m = 0.02;
            p.effects.judder.amplitude = 0.02;
        }),
    ];
    let run = braking();
    let refs: Vec<&Model> = models.iter().collect();
    let together = predict_each(&refs, &run);
    assert_eq!(together.len(), models.len());
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    for (m, p) in models.iter().zip(&together) {
        let alone = predict(m, &run);
        assert_eq!(bits(&p.smooth_n), bits(&alone.smooth_n), "{:?}", m.params().effects.active());
        assert_eq!(bits(&p.oscillation_n), bits(&alone.oscillation_n));
    }
    // The models differ, so a mix-up of their predictions would show.
    assert_ne!(bits(&together[0].smooth_n), bits(&together[1].smooth_n));
}
