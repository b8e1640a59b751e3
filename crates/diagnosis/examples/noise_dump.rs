// scratch (not committed): per-run raw slip sigma quantiles of campaigns
fn main() {
    for path in std::env::args().skip(1) {
        let c = qualityrail_campaign::read::read_path(std::path::Path::new(&path)).unwrap();
        let runs: Vec<&qualityrail_campaign::Run> = c.runs.iter().collect();
        let est = qualityrail_fit::noise::estimate_runs(&runs);
        let mut s: Vec<f64> = est.iter().filter_map(|e| e.as_ref().ok()).map(|n| n.slip_sigma).collect();
        let mut f: Vec<f64> = est.iter().filter_map(|e| e.as_ref().ok()).map(|n| n.force_sigma_n).collect();
        s.sort_by(f64::total_cmp); f.sort_by(f64::total_cmp);
        let q = |v: &Vec<f64>, p: f64| v[((v.len() - 1) as f64 * p) as usize];
        println!("{path}: n {} slip σ min {:.2e} q25 {:.2e} med {:.2e} q75 {:.2e} max {:.2e}; force σ med {:.1}; below 5e-4: {}", s.len(), s[0], q(&s, 0.25), q(&s, 0.5), q(&s, 0.75), s[s.len() - 1], q(&f, 0.5), s.iter().filter(|&&x| x < 5e-4).count());
    }
}
