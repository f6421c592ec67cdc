//! Link impairments between a simulated receiver and the console: packet loss and extra delay.
//!
//! Owns the pure, seeded decision for each frame (dropped, or sent at its due time plus the
//! delay); the UDP emitter applies it, so tests can check the statistics without sockets.

use rand::rngs::Xoshiro256PlusPlus;
use rand::{RngExt, SeedableRng};

/// What the link does to frames, settable at run time.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LinkImpairment {
    /// Probability in [0, 1] that a frame is lost.
    pub loss_probability: f64,
    /// Added to every frame's due time, seconds (>= 0).
    pub extra_delay_s: f64,
}

impl LinkImpairment {
    /// Probability clamped to [0, 1], delay to >= 0; NaN counts as 0.
    pub fn sanitised(self) -> Self {
        let clean = |x: f64| if x.is_nan() { 0.0 } else { x };
        Self {
            loss_probability: clean(self.loss_probability).clamp(0.0, 1.0),
            extra_delay_s: clean(self.extra_delay_s).max(0.0),
        }
    }
}

/// The impairment with its own seeded generator.
#[derive(Clone, Debug)]
pub struct Link {
    impairment: LinkImpairment,
    rng: Xoshiro256PlusPlus,
}

impl Link {
    pub fn new(impairment: LinkImpairment, seed: u64) -> Self {
        Self {
            impairment: impairment.sanitised(),
            rng: Xoshiro256PlusPlus::seed_from_u64(seed),
        }
    }

    pub fn impairment(&self) -> LinkImpairment {
        self.impairment
    }

    pub fn set(&mut self, impairment: LinkImpairment) {
        self.impairment = impairment.sanitised();
    }

    /// `None` if the frame due at `due_s` is lost, else when to send it.
    pub fn admit(&mut self, due_s: f64) -> Option<f64> {
        let draw: f64 = self.rng.random();
        (draw >= self.impairment.loss_probability).then_some(due_s + self.impairment.extra_delay_s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn loss_and_delay_are_applied_at_their_rates() {
        let mut link = Link::new(
            LinkImpairment {
                loss_probability: 0.3,
                extra_delay_s: 0.25,
            },
            9,
        );
        let sent: Vec<f64> = (0..10_000)
            .filter_map(|i| link.admit(f64::from(i)))
            .collect();
        let lost = 10_000 - sent.len();
        assert!((2_800..3_200).contains(&lost), "{lost} lost");
        assert!(sent.iter().all(|t| (t.fract() - 0.25).abs() < 1e-9));
        link.set(LinkImpairment {
            loss_probability: 1.0,
            extra_delay_s: 0.0,
        });
        assert!((0..100).all(|i| link.admit(f64::from(i)).is_none()));
        link.set(LinkImpairment::default());
        assert!((0..100).all(|i| link.admit(f64::from(i)) == Some(f64::from(i))));
    }

    #[test]
    fn nonsense_settings_are_clamped() {
        let odd = LinkImpairment {
            loss_probability: f64::NAN,
            extra_delay_s: -3.0,
        }
        .sanitised();
        assert_eq!(odd, LinkImpairment::default());
        let high = LinkImpairment {
            loss_probability: 7.0,
            extra_delay_s: 1.0,
        };
        assert_eq!(high.sanitised().loss_probability, 1.0);
    }
}
