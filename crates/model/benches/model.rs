//! One steady QUALITYRAIL evaluation (surfaces included) beside one Magic Formula Fx0
//! evaluation with load-dependent coefficients, over varying inputs.
//!
//! Each measured iteration evaluates all 1024 operating points of a fixed
//! pseudo-random set once (slip −1.1…1.1, load 12–38 kN, speed −0.5…5.5 m/s,
//! wetness 0…1), so the figure per element is the cost of one evaluation. The same
//! points repeat in every iteration, so the branch predictor learns the choice between
//! parabola and straight part; along a simulated run consecutive slips are close and
//! that branch is well predicted too.
//!
//! The row "points reused" is the co-simulation's usual case (issue #11): load, speed and
//! wetness held over blocks of [`BLOCK`] evaluations while the slip changes, the
//! defining points computed once per block ([`Model::points_at`], checked per evaluation)
//! and every evaluation [`Model::steady_at`] (equal to `steady` bit for bit).
//!
//! Run: `cargo bench -p qualityrail-model --bench model -- --warm-up-time 1 --measurement-time 3`

use criterion::{black_box, criterion_group, criterion_main, Criterion, Throughput};
use qualityrail_model::{MagicFormula, Model, Operating, Params};

const N: usize = 1024;
/// Evaluations per held load, speed and wetness in the "points reused" row.
const BLOCK: usize = 16;

/// N operating points spread over slip, load, speed and wetness (a fixed LCG).
fn inputs() -> Vec<Operating> {
    let mut x: u64 = 0x2545_F491_4F6C_DD1D;
    let mut next = || {
        x = x.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1_442_695_040_888_963_407);
        (x >> 11) as f64 / (1u64 << 53) as f64
    };
    (0..N)
        .map(|_| Operating {
            slip: 2.2 * next() - 1.1,
            load_n: 12_000.0 + 26_000.0 * next(),
            speed_mps: 6.0 * next() - 0.5,
            wetness: next(),
        })
        .collect()
}

/// [`inputs`] with load, speed and wetness held over blocks of [`BLOCK`] (those of the
/// block's first point), the slips as they are.
fn held_inputs() -> Vec<Operating> {
    let ops = inputs();
    ops.iter()
        .enumerate()
        .map(|(k, op)| Operating { slip: op.slip, ..ops[k - k % BLOCK] })
        .collect()
}

fn bench(c: &mut Criterion) {
    let model = Model::new(Params::default_tyre()).unwrap();
    let mf = MagicFormula::default();
    let ops = inputs();
    let held = held_inputs();
    for op in &held {
        assert_eq!(model.steady_at(op, &model.points_at(op)), model.steady(op));
    }
    let mut g = c.benchmark_group("per evaluation");
    g.throughput(Throughput::Elements(N as u64));
    g.bench_function("qualityrail steady (all outputs, surfaces incl.)", |b| {
        b.iter(|| {
            for op in &ops {
                black_box(model.steady(black_box(op)));
            }
        })
    });
    g.bench_function("qualityrail steady force only", |b| {
        b.iter(|| {
            for op in &ops {
                black_box(model.steady(black_box(op)).force_n);
            }
        })
    });
    g.bench_function("qualityrail steady_at, points reused (load, speed, wetness held per 16)", |b| {
        b.iter(|| {
            let mut at = model.points_at(&held[0]);
            for op in &held {
                let op = black_box(op);
                if !at.matches(op) {
                    at = model.points_at(op);
                }
                black_box(model.steady_at(op, &at));
            }
        })
    });
    g.bench_function("magic formula Fx0 (load-dependent B, C, D, E)", |b| {
        b.iter(|| {
            for op in &ops {
                let op = black_box(op);
                black_box(mf.force(op.slip, op.load_n));
            }
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
