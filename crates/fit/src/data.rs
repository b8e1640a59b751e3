//! The samples of one scenario gathered into flat vectors, and the rail condition.

use qualityrail_campaign::{Campaign, Scenario};

use crate::noise::RunNoise;

/// The rail condition a surface set belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Condition {
    /// Wetness 0: the `[dry]` surfaces.
    Dry,
    /// Wetness 1: the `[wet]` surfaces.
    Wet,
}

impl Condition {
    /// Both conditions, dry first.
    pub const BOTH: [Condition; 2] = [Condition::Dry, Condition::Wet];

    /// The condition of a nominal wetness (1): `None` unless exactly 0 or 1 (the model
    /// blends the two surface sets in between; such scenarios are not fitted directly).
    pub fn of_wetness(wetness: f64) -> Option<Condition> {
        if wetness == 0.0 {
            Some(Condition::Dry)
        } else if wetness == 1.0 {
            Some(Condition::Wet)
        } else {
            None
        }
    }

    /// `dry` or `wet`: the TOML table name.
    pub fn name(self) -> &'static str {
        match self {
            Condition::Dry => "dry",
            Condition::Wet => "wet",
        }
    }

    /// The wetness (1) of the condition.
    pub fn wetness(self) -> f64 {
        match self {
            Condition::Dry => 0.0,
            Condition::Wet => 1.0,
        }
    }
}

/// The samples of one scenario, over all its runs, in run order.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct ScenarioData {
    /// The scenario's name.
    pub name: String,
    /// Nominal load (N).
    pub load_n: f64,
    /// Nominal speed (m/s).
    pub speed_mps: f64,
    /// Nominal wetness (1).
    pub wetness: f64,
    /// Slips (1).
    pub slip: Vec<f64>,
    /// Vertical loads (N).
    pub load: Vec<f64>,
    /// Speeds (m/s).
    pub speed: Vec<f64>,
    /// Wetness values (1).
    pub wet: Vec<f64>,
    /// Measured forces (N).
    pub force: Vec<f64>,
    /// Variance of each sample's slip noise (1); empty = slip recorded exactly.
    pub slip_var: Vec<f64>,
    /// Variance of each sample's force noise (N²); empty = unknown (ordinary fit).
    pub force_var: Vec<f64>,
}

impl ScenarioData {
    /// Gathers the samples of `scenario` from `campaign`.
    pub fn gather(campaign: &Campaign, scenario: &Scenario) -> ScenarioData {
        let mut d = ScenarioData {
            name: scenario.name.clone(),
            load_n: scenario.load_n,
            speed_mps: scenario.speed_mps,
            wetness: scenario.wetness,
            ..ScenarioData::default()
        };
        for &r in &scenario.runs {
            let run = &campaign.runs[r];
            d.slip.extend_from_slice(&run.slip);
            d.load.extend_from_slice(&run.load_n);
            d.speed.extend_from_slice(&run.speed_mps);
            d.wet.extend_from_slice(&run.wetness);
            d.force.extend_from_slice(&run.force_n);
        }
        d
    }

    /// Gathers the samples of `scenario` with the measurement noise of its runs
    /// (`noise[r]` for campaign run r, `None` where it could not be estimated): each
    /// run's slip has its rolling-radius offset undone ([`RunNoise::true_slip`]) and
    /// every sample carries its run's slip and force noise variances. A run without a
    /// noise estimate keeps its slip as recorded, with no slip noise and the median force
    /// noise of the others. Without any estimate this is [`ScenarioData::gather`].
    pub fn gather_measured(campaign: &Campaign, scenario: &Scenario, noise: &[Option<RunNoise>]) -> ScenarioData {
        let mut d = ScenarioData::gather(campaign, scenario);
        let known: Vec<&RunNoise> = scenario.runs.iter().filter_map(|&r| noise.get(r).and_then(|n| n.as_ref())).collect();
        if known.is_empty() {
            return d;
        }
        let mut sigmas: Vec<f64> = known.iter().map(|n| n.force_sigma_n).collect();
        sigmas.sort_by(f64::total_cmp);
        let fallback = sigmas[sigmas.len() / 2];
        let mut k = 0;
        for &r in &scenario.runs {
            let len = campaign.runs[r].len();
            let n = noise.get(r).and_then(|n| n.as_ref());
            for s in &mut d.slip[k..k + len] {
                if let Some(n) = n {
                    *s = n.true_slip(*s);
                }
            }
            let slip_var = n.map_or(0.0, |n| (n.effective_slip_sigma() / (1.0 + n.slip_offset)).powi(2));
            let force_sigma = n.map_or(fallback, |n| n.force_sigma_n);
            d.slip_var.extend(std::iter::repeat_n(slip_var, len));
            d.force_var.extend(std::iter::repeat_n(force_sigma * force_sigma, len));
            k += len;
        }
        d
    }

    /// Whether any sample has slip noise (then the fit treats the slip as measured).
    pub fn noisy_slip(&self) -> bool {
        self.slip_var.iter().any(|v| *v > 0.0) && self.force_var.len() == self.slip.len()
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.slip.len()
    }

    /// Whether there are no samples.
    pub fn is_empty(&self) -> bool {
        self.slip.is_empty()
    }

    /// The rail condition of the nominal wetness, if it is 0 or 1.
    pub fn condition(&self) -> Option<Condition> {
        Condition::of_wetness(self.wetness)
    }
}
