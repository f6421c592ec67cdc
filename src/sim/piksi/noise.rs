//! Position and velocity error models of a simulated receiver, per fix mode, calibrated on the
//! paper's Table 1.
//!
//! Owns: the noise profiles ([`NoiseProfile::rtk`], [`NoiseProfile::conventional`]) and the
//! error processes that realise them. Each axis of the position error (east, north, up) is a
//! first-order Gauss-Markov process plus white noise:
//!
//! `x[k+1] = phi x[k] + sqrt(1 - phi²) sigma_gm n[k]`, `phi = exp(-dt / tau)` (the exact
//! discretisation, so the stationary variance is `sigma_gm²` at any step), error
//! `= x[k] + sigma_w w[k]`, per-axis one-sigma `sqrt(sigma_gm² + sigma_w²)`.
//!
//! Every process starts from its stationary distribution (`x[0] ~ N(0, sigma_gm²)`), so a run of
//! any length is a piece of the steady state and many short seeded runs pooled together have the
//! ensemble statistics. For a circular Gaussian with per-axis sigma `s`,
//! CEP95 = `s sqrt(-2 ln 0.05)` = 2.4477 s, which fixes the horizontal sigmas:
//!
//! | profile, mode | horizontal per axis | vertical | tau | white (h, v) | why |
//! |---|---|---|---|---|---|
//! | rtk, fixed | 0.017 / 2.4477 = 6.95 mm | 20 mm | 5 s | 2 mm, 4 mm | Table 1; carrier-phase errors of a moving head antenna (multipath, residual atmosphere) decorrelate over seconds; mm-level phase noise on top |
//! | rtk, float | 0.30 m | 0.45 m | 10 s | 2 cm, 3 cm | DESIGN's nominal float accuracy (not in Table 1); ambiguities wander over seconds |
//! | rtk, spp | 2.0 m | 3.0 m | 100 s | 10 cm, 15 cm | DESIGN's nominal single point (the receiver alone, no IMU or baro) |
//! | conventional, spp | 1.68 / 2.4477 = 0.686 m | 0.108 m | 60 s (h), 100 s (v) | 5 cm, 2 cm | Table 1 (GPS+IMU+baro); code-phase errors (ionosphere, ephemeris, clock, multipath) change with the satellite geometry over a minute or more: Table 1's loop-closure error, 1.058 m after about a minute's walk, is what a 60 s time constant gives for this sigma (300 s gave half of it); the IMU smooths the short-term noise away and the barometer holds the height, drifting with the weather |
//!
//! Velocity errors are white (Doppler): rtk 2 cm/s horizontal and 3 cm/s vertical,
//! conventional 5 and 8 cm/s.

use rand::Rng;
use rand_distr::{Distribution, StandardNormal};

use crate::core::geometry::Vec3;
use crate::tracking::FixMode;

/// CEP95 over the per-axis sigma of a circular 2-D Gaussian: sqrt(-2 ln 0.05).
pub const CEP95_OVER_SIGMA: f64 = 2.447_746_830_680_816;

/// One axis's error: a Gauss-Markov process plus white noise.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AxisNoise {
    /// Stationary standard deviation of the Gauss-Markov part.
    pub markov_sigma_m: f64,
    pub time_constant_s: f64,
    pub white_sigma_m: f64,
}

impl AxisNoise {
    /// The axis whose total one-sigma is `sigma_m`, `white_sigma_m` of it white.
    pub fn with_total(sigma_m: f64, white_sigma_m: f64, time_constant_s: f64) -> Self {
        Self {
            markov_sigma_m: (sigma_m * sigma_m - white_sigma_m * white_sigma_m).sqrt(),
            time_constant_s,
            white_sigma_m,
        }
    }

    /// Total stationary one-sigma.
    pub fn sigma_m(&self) -> f64 {
        self.markov_sigma_m.hypot(self.white_sigma_m)
    }
}

/// The errors and what the receiver reports in one fix mode.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ModeNoise {
    /// East and north alike.
    pub horizontal: AxisNoise,
    pub vertical: AxisNoise,
    pub n_sats: u8,
}

/// A receiver's error model: which modes it reaches and how good each is.
#[derive(Clone, Debug, PartialEq)]
pub struct NoiseProfile {
    pub name: &'static str,
    /// Fixed and float RTK, when the profile has a base station.
    pub fixed: Option<ModeNoise>,
    pub float: Option<ModeNoise>,
    pub spp: ModeNoise,
    /// After an outage, RTK reports float this long before it fixes again (ambiguity
    /// resolution).
    pub float_before_fixed_s: f64,
    pub velocity_horizontal_sigma_m_s: f64,
    pub velocity_vertical_sigma_m_s: f64,
}

impl NoiseProfile {
    /// Piksi RTK (Table 1: CEP95 0.017 m, altitude sigma 0.020 m when fixed).
    pub fn rtk() -> Self {
        Self {
            name: "rtk",
            fixed: Some(ModeNoise {
                horizontal: AxisNoise::with_total(0.017 / CEP95_OVER_SIGMA, 0.002, 5.0),
                vertical: AxisNoise::with_total(0.020, 0.004, 5.0),
                n_sats: 15,
            }),
            float: Some(ModeNoise {
                horizontal: AxisNoise::with_total(0.30, 0.02, 10.0),
                vertical: AxisNoise::with_total(0.45, 0.03, 10.0),
                n_sats: 13,
            }),
            spp: ModeNoise {
                horizontal: AxisNoise::with_total(2.0, 0.10, 100.0),
                vertical: AxisNoise::with_total(3.0, 0.15, 100.0),
                n_sats: 11,
            },
            float_before_fixed_s: 2.0,
            velocity_horizontal_sigma_m_s: 0.02,
            velocity_vertical_sigma_m_s: 0.03,
        }
    }

    /// Conventional GPS+IMU+baro (Table 1: CEP95 1.68 m, altitude sigma 0.108 m), reported as
    /// single point with no baseline.
    pub fn conventional() -> Self {
        Self {
            name: "conventional",
            fixed: None,
            float: None,
            spp: ModeNoise {
                horizontal: AxisNoise::with_total(1.68 / CEP95_OVER_SIGMA, 0.05, 60.0),
                vertical: AxisNoise::with_total(0.108, 0.02, 100.0),
                n_sats: 10,
            },
            float_before_fixed_s: 0.0,
            velocity_horizontal_sigma_m_s: 0.05,
            velocity_vertical_sigma_m_s: 0.08,
        }
    }

    /// The best mode the profile reaches.
    pub fn best_mode(&self) -> FixMode {
        if self.fixed.is_some() {
            FixMode::Fixed
        } else if self.float.is_some() {
            FixMode::Float
        } else {
            FixMode::Spp
        }
    }

    /// `wanted`, or the best mode below it that the profile has (Invalid stays Invalid).
    pub fn reachable(&self, wanted: FixMode) -> FixMode {
        match wanted {
            FixMode::Fixed if self.fixed.is_some() => FixMode::Fixed,
            FixMode::Fixed | FixMode::Float if self.float.is_some() => FixMode::Float,
            FixMode::Invalid => FixMode::Invalid,
            _ => FixMode::Spp,
        }
    }

    /// The mode's noise, `None` for modes the profile never reports.
    pub fn mode(&self, mode: FixMode) -> Option<&ModeNoise> {
        match mode {
            FixMode::Fixed => self.fixed.as_ref(),
            FixMode::Float => self.float.as_ref(),
            FixMode::Spp => Some(&self.spp),
            _ => None,
        }
    }
}

fn normal(rng: &mut impl Rng) -> f64 {
    StandardNormal.sample(rng)
}

/// A running east-north-up error for one mode.
#[derive(Clone, Debug, PartialEq)]
pub struct ErrorProcess {
    noise: ModeNoise,
    markov_m: Vec3,
}

impl ErrorProcess {
    /// Started from the stationary distribution.
    pub fn new(noise: ModeNoise, rng: &mut impl Rng) -> Self {
        let sigmas = Self::axes(&noise).map(|a| a.markov_sigma_m);
        let markov_m = Vec3::from_fn(|i, _| sigmas[i] * normal(rng));
        Self { noise, markov_m }
    }

    fn axes(noise: &ModeNoise) -> [AxisNoise; 3] {
        [noise.horizontal, noise.horizontal, noise.vertical]
    }

    /// Advance the Gauss-Markov part by `dt_s` (exactly).
    pub fn step(&mut self, dt_s: f64, rng: &mut impl Rng) {
        for (i, axis) in Self::axes(&self.noise).iter().enumerate() {
            let phi = (-dt_s / axis.time_constant_s).exp();
            let drive = (1.0 - phi * phi).sqrt() * axis.markov_sigma_m;
            self.markov_m[i] = phi * self.markov_m[i] + drive * normal(rng);
        }
    }

    /// The error now: the Gauss-Markov state plus a fresh white draw.
    pub fn sample_m(&self, rng: &mut impl Rng) -> Vec3 {
        let axes = Self::axes(&self.noise);
        self.markov_m + Vec3::from_fn(|i, _| axes[i].white_sigma_m * normal(rng))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand::rngs::Xoshiro256PlusPlus;

    #[test]
    fn profiles_hit_table_1_by_construction() {
        let fixed = NoiseProfile::rtk().fixed.expect("rtk fixes");
        assert!((fixed.horizontal.sigma_m() * CEP95_OVER_SIGMA - 0.017).abs() < 1e-12);
        assert!((fixed.vertical.sigma_m() - 0.020).abs() < 1e-12);
        let spp = NoiseProfile::conventional().spp;
        assert!((spp.horizontal.sigma_m() * CEP95_OVER_SIGMA - 1.68).abs() < 1e-12);
        assert!((spp.vertical.sigma_m() - 0.108).abs() < 1e-12);
        assert!((CEP95_OVER_SIGMA - (-2.0 * 0.05f64.ln()).sqrt()).abs() < 1e-15);
    }

    #[test]
    fn conventional_falls_back_to_single_point() {
        let c = NoiseProfile::conventional();
        assert_eq!(c.best_mode(), FixMode::Spp);
        assert_eq!(c.reachable(FixMode::Fixed), FixMode::Spp);
        assert_eq!(c.reachable(FixMode::Invalid), FixMode::Invalid);
        assert_eq!(
            NoiseProfile::rtk().reachable(FixMode::Float),
            FixMode::Float
        );
    }

    #[test]
    fn the_process_is_stationary_with_its_time_constant() {
        let noise = ModeNoise {
            horizontal: AxisNoise::with_total(1.0, 0.0, 2.0),
            vertical: AxisNoise::with_total(0.5, 0.0, 2.0),
            n_sats: 0,
        };
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(3);
        let dt_s = 0.1;
        let (mut sum_sq, mut sum_lag, mut n) = (0.0, 0.0, 0.0);
        // Many short runs, each from the stationary distribution.
        for _ in 0..4000 {
            let mut p = ErrorProcess::new(noise, &mut rng);
            for _ in 0..5 {
                let before = p.markov_m.x;
                p.step(dt_s, &mut rng);
                sum_sq += before * before;
                sum_lag += before * p.markov_m.x;
                n += 1.0;
            }
        }
        let variance = sum_sq / n;
        let correlation = sum_lag / sum_sq;
        assert!((variance - 1.0).abs() < 0.05, "variance {variance}");
        let expected = (-dt_s / 2.0f64).exp();
        assert!(
            (correlation - expected).abs() < 0.01,
            "{correlation} vs {expected}"
        );
    }
}
