//! Wind: a steady mean plus seeded gusts, the air the simulated Solo's drag works against.
//!
//! Owns [`WindConfig`] and the gust process. Gusts are first-order Gauss-Markov per axis (the
//! simplest process with the Dryden model's low-pass spectrum: exponentially correlated, with
//! correlation time `gust_time_constant_s`, about L/V for a turbulence scale L of tens of metres
//! at a few m/s), stepped exactly so any step size gives the same statistics. Vertical gusts
//! are a third of the horizontal, as near the ground. Calm (no wind) by default.

use rand::SeedableRng;
use rand::rngs::Xoshiro256PlusPlus;
use rand_distr::{Distribution, StandardNormal};

use crate::core::geometry::Vec3;

/// Vertical gust sigma over horizontal.
const VERTICAL_GUST_RATIO: f64 = 1.0 / 3.0;

/// The wind the vehicle flies in, settable at run time.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WindConfig {
    /// The steady wind, ENU m/s (the direction the air moves to).
    pub mean_m_s: Vec3,
    /// One-sigma horizontal gust speed per axis, m/s (>= 0).
    pub gust_sigma_m_s: f64,
    /// Gust correlation time, s (> 0).
    pub gust_time_constant_s: f64,
}

impl WindConfig {
    /// No wind at all.
    pub fn calm() -> Self {
        Self {
            mean_m_s: Vec3::zeros(),
            gust_sigma_m_s: 0.0,
            gust_time_constant_s: 2.0,
        }
    }

    /// A light breeze: 3 m/s from the west with 0.7 m/s gusts (Beaufort 2).
    pub fn light() -> Self {
        Self {
            mean_m_s: Vec3::new(3.0, 0.0, 0.0),
            gust_sigma_m_s: 0.7,
            gust_time_constant_s: 3.0,
        }
    }

    /// Negative or NaN sigmas to 0, time constants to at least 10 ms, NaN means to 0.
    pub fn sanitised(self) -> Self {
        let clean = |x: f64| if x.is_finite() { x } else { 0.0 };
        Self {
            mean_m_s: self.mean_m_s.map(clean),
            gust_sigma_m_s: clean(self.gust_sigma_m_s).max(0.0),
            gust_time_constant_s: if self.gust_time_constant_s.is_finite() {
                self.gust_time_constant_s.max(0.01)
            } else {
                2.0
            },
        }
    }
}

impl Default for WindConfig {
    fn default() -> Self {
        Self::calm()
    }
}

/// The wind model: its configuration and the running gust.
#[derive(Clone, Debug)]
pub struct Wind {
    config: WindConfig,
    gust_m_s: Vec3,
    rng: Xoshiro256PlusPlus,
}

impl Wind {
    pub fn new(config: WindConfig, seed: u64) -> Self {
        Self {
            config: config.sanitised(),
            gust_m_s: Vec3::zeros(),
            rng: Xoshiro256PlusPlus::seed_from_u64(seed),
        }
    }

    pub fn config(&self) -> WindConfig {
        self.config
    }

    /// Change the wind; the gust carries on from where it is.
    pub fn set(&mut self, config: WindConfig) {
        self.config = config.sanitised();
    }

    /// The wind now, ENU m/s.
    pub fn velocity_m_s(&self) -> Vec3 {
        self.config.mean_m_s + self.gust_m_s
    }

    /// Advance the gusts by `dt_s` (exact discretisation of the Gauss-Markov process).
    pub fn step(&mut self, dt_s: f64) {
        let sigma = self.config.gust_sigma_m_s;
        if sigma <= 0.0 {
            self.gust_m_s = Vec3::zeros();
            return;
        }
        let phi = (-dt_s / self.config.gust_time_constant_s).exp();
        let drive = (1.0 - phi * phi).sqrt();
        let sigmas = [sigma, sigma, sigma * VERTICAL_GUST_RATIO];
        for (k, s) in sigmas.iter().enumerate() {
            let n: f64 = StandardNormal.sample(&mut self.rng);
            self.gust_m_s[k] = phi * self.gust_m_s[k] + s * drive * n;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn calm_is_still_and_gusts_have_their_sigma() {
        let mut calm = Wind::new(WindConfig::calm(), 1);
        calm.step(0.01);
        assert_eq!(calm.velocity_m_s(), Vec3::zeros());
        let mut wind = Wind::new(WindConfig::light(), 7);
        let n = 200_000;
        let (mut sum, mut sum_sq) = (Vec3::zeros(), 0.0);
        for _ in 0..n {
            wind.step(0.05);
            let v = wind.velocity_m_s();
            sum += v;
            sum_sq += (v.x - 3.0).powi(2);
        }
        let mean = sum / f64::from(n);
        assert!((mean - Vec3::new(3.0, 0.0, 0.0)).norm() < 0.1, "{mean:?}");
        let sigma = (sum_sq / f64::from(n)).sqrt();
        assert!((sigma - 0.7).abs() < 0.07, "{sigma}");
    }

    #[test]
    fn nonsense_is_sanitised_and_seeds_repeat() {
        let odd = WindConfig {
            mean_m_s: Vec3::new(f64::NAN, 1.0, 0.0),
            gust_sigma_m_s: -1.0,
            gust_time_constant_s: 0.0,
        }
        .sanitised();
        assert_eq!(odd.mean_m_s, Vec3::new(0.0, 1.0, 0.0));
        assert_eq!(odd.gust_sigma_m_s, 0.0);
        assert!(odd.gust_time_constant_s > 0.0);
        let run = |seed| {
            let mut w = Wind::new(WindConfig::light(), seed);
            (0..100).for_each(|_| w.step(0.01));
            w.velocity_m_s()
        };
        assert_eq!(run(3), run(3));
        assert_ne!(run(3), run(4));
    }
}
