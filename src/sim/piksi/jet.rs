//! Second-order jets: a quantity with its first and second time derivatives, carried through
//! arithmetic and `sin`/`cos` by the chain rule.
//!
//! Owns only this small algebra. The motion scripts are written once as functions of a time jet,
//! so positions, velocities and accelerations (and from them the IMU readings) come from one
//! formula and cannot disagree.

use std::ops::{Add, Mul, Neg, Sub};

use crate::core::geometry::Vec3;

/// `value`, `rate` (d/dt) and `accel` (d²/dt²) of one scalar.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Jet {
    pub value: f64,
    pub rate: f64,
    pub accel: f64,
}

impl Jet {
    pub const fn constant(value: f64) -> Self {
        Self {
            value,
            rate: 0.0,
            accel: 0.0,
        }
    }

    /// Time itself at `t_s`: rate 1, no acceleration.
    pub const fn time(t_s: f64) -> Self {
        Self {
            value: t_s,
            rate: 1.0,
            accel: 0.0,
        }
    }

    pub fn sin(self) -> Self {
        let (s, c) = self.value.sin_cos();
        Self {
            value: s,
            rate: c * self.rate,
            accel: c * self.accel - s * self.rate * self.rate,
        }
    }

    /// `1 / self` (the value must not be 0).
    pub fn recip(self) -> Self {
        let inverse = 1.0 / self.value;
        Self {
            value: inverse,
            rate: -self.rate * inverse * inverse,
            accel: (2.0 * self.rate * self.rate * inverse - self.accel) * inverse * inverse,
        }
    }

    pub fn cos(self) -> Self {
        let (s, c) = self.value.sin_cos();
        Self {
            value: c,
            rate: -s * self.rate,
            accel: -s * self.accel - c * self.rate * self.rate,
        }
    }
}

impl Add for Jet {
    type Output = Jet;
    fn add(self, other: Jet) -> Jet {
        Jet {
            value: self.value + other.value,
            rate: self.rate + other.rate,
            accel: self.accel + other.accel,
        }
    }
}

impl Add<f64> for Jet {
    type Output = Jet;
    fn add(self, other: f64) -> Jet {
        Jet {
            value: self.value + other,
            ..self
        }
    }
}

impl Sub for Jet {
    type Output = Jet;
    fn sub(self, other: Jet) -> Jet {
        self + -other
    }
}

impl Neg for Jet {
    type Output = Jet;
    fn neg(self) -> Jet {
        self * -1.0
    }
}

impl Mul<f64> for Jet {
    type Output = Jet;
    fn mul(self, k: f64) -> Jet {
        Jet {
            value: self.value * k,
            rate: self.rate * k,
            accel: self.accel * k,
        }
    }
}

impl Mul for Jet {
    type Output = Jet;
    fn mul(self, other: Jet) -> Jet {
        Jet {
            value: self.value * other.value,
            rate: self.rate * other.value + self.value * other.rate,
            accel: self.accel * other.value
                + 2.0 * self.rate * other.rate
                + self.value * other.accel,
        }
    }
}

/// A vector of jets (ENU or body axes).
pub type Jet3 = [Jet; 3];

pub fn constant3(v: Vec3) -> Jet3 {
    [Jet::constant(v.x), Jet::constant(v.y), Jet::constant(v.z)]
}

pub fn value3(j: &Jet3) -> Vec3 {
    Vec3::new(j[0].value, j[1].value, j[2].value)
}

pub fn rate3(j: &Jet3) -> Vec3 {
    Vec3::new(j[0].rate, j[1].rate, j[2].rate)
}

pub fn accel3(j: &Jet3) -> Vec3 {
    Vec3::new(j[0].accel, j[1].accel, j[2].accel)
}

pub fn add3(a: &Jet3, b: &Jet3) -> Jet3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

#[cfg(test)]
mod tests {
    use super::*;

    /// f(t) = sin(0.7 t) cos(1.3 t) t + 2, against central differences.
    fn f(t: Jet) -> Jet {
        (t * 0.7).sin() * (t * 1.3).cos() * t + 2.0
    }

    #[test]
    fn reciprocals_match_finite_differences() {
        let g = |t: Jet| (t * t * 0.5 + (t * 2.0).sin() + 3.0).recip();
        let h = 1e-4;
        for t_s in [0.0, 0.9, -2.0] {
            let j = g(Jet::time(t_s));
            let at = |t: f64| g(Jet::constant(t)).value;
            let rate = (at(t_s + h) - at(t_s - h)) / (2.0 * h);
            let accel = (at(t_s + h) - 2.0 * at(t_s) + at(t_s - h)) / (h * h);
            assert!((j.rate - rate).abs() < 1e-7, "{j:?} {rate}");
            assert!((j.accel - accel).abs() < 1e-5, "{j:?} {accel}");
        }
    }

    #[test]
    fn derivatives_match_finite_differences() {
        let h = 1e-4;
        for t_s in [0.0, 0.4, 2.5, -1.2] {
            let j = f(Jet::time(t_s));
            let at = |t: f64| f(Jet::constant(t)).value;
            let rate = (at(t_s + h) - at(t_s - h)) / (2.0 * h);
            let accel = (at(t_s + h) - 2.0 * at(t_s) + at(t_s - h)) / (h * h);
            assert!((j.value - at(t_s)).abs() < 1e-15);
            assert!((j.rate - rate).abs() < 1e-7, "{j:?} {rate}");
            assert!((j.accel - accel).abs() < 1e-5, "{j:?} {accel}");
        }
    }
}
