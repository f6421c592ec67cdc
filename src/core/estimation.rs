//! State estimation for a tracker (DESIGN section 8): a constant-velocity Kalman filter on ENU
//! position and velocity, fed by GNSS position and velocity fixes whose noise comes from the fix
//! mode and the receiver's accuracy figures.
//!
//! Model: state `x = [p; v]` (metres, metres per second), `p' = v`, `v' = a` with `a` white
//! acceleration of spectral density `q` per axis (m^2/s^3). Over `dt` the transition is
//! `F = [I, dt I; 0, I]` and the process noise `Q = q [dt^3/3 I, dt^2/2 I; dt^2/2 I, dt I]`
//! (the exact discretisation of the white-acceleration model). Updates use the Joseph form, which
//! keeps the covariance symmetric and positive definite whatever the gain. Pure: time is an
//! argument.

use nalgebra::{Matrix3, Matrix6, SMatrix, Vector6};

/// The safety sphere grows by this many one-sigma position uncertainties (three: the person is
/// inside the grown sphere with better than 99% confidence per axis).
pub const UNCERTAINTY_SIGMAS: f64 = 3.0;

use crate::core::geometry::Vec3;

type Matrix3x6 = SMatrix<f64, 3, 6>;

/// Position and velocity with their covariance.
#[derive(Clone, Debug, PartialEq)]
pub struct KinematicFilter {
    /// `[p; v]`, ENU.
    pub state: Vector6<f64>,
    pub covariance: Matrix6<f64>,
    /// White-acceleration spectral density per axis, m^2/s^3.
    pub process_noise: f64,
    /// Time of the state, seconds.
    pub t_s: f64,
}

impl KinematicFilter {
    /// Start at a first position fix with its per-axis standard deviations (velocity unknown:
    /// `initial_speed_sigma_m_s` per axis).
    pub fn new(
        t_s: f64,
        position_m: Vec3,
        position_sigma_m: Vec3,
        initial_speed_sigma_m_s: f64,
        process_noise: f64,
    ) -> Self {
        let mut state = Vector6::zeros();
        state.fixed_rows_mut::<3>(0).copy_from(&position_m);
        let mut covariance = Matrix6::zeros();
        for i in 0..3 {
            covariance[(i, i)] = position_sigma_m[i].powi(2);
            covariance[(i + 3, i + 3)] = initial_speed_sigma_m_s.powi(2);
        }
        Self {
            state,
            covariance,
            process_noise,
            t_s,
        }
    }

    pub fn position_m(&self) -> Vec3 {
        self.state.fixed_rows::<3>(0).into_owned()
    }

    pub fn velocity_m_s(&self) -> Vec3 {
        self.state.fixed_rows::<3>(3).into_owned()
    }

    /// The largest per-axis position standard deviation, metres (what the planner adds to
    /// `d_min`).
    pub fn position_sigma_m(&self) -> f64 {
        (0..3)
            .map(|i| self.covariance[(i, i)])
            .fold(0.0, f64::max)
            .sqrt()
    }

    /// Move the state to `t_s` (no-op for a time at or before the state's).
    pub fn predict(&mut self, t_s: f64) {
        let dt = t_s - self.t_s;
        if dt.is_nan() || dt <= 0.0 {
            return;
        }
        let mut f = Matrix6::identity();
        let mut q = Matrix6::zeros();
        let qd = self.process_noise;
        for i in 0..3 {
            f[(i, i + 3)] = dt;
            q[(i, i)] = qd * dt.powi(3) / 3.0;
            q[(i, i + 3)] = qd * dt.powi(2) / 2.0;
            q[(i + 3, i)] = qd * dt.powi(2) / 2.0;
            q[(i + 3, i + 3)] = qd * dt;
        }
        self.state = f * self.state;
        self.covariance = f * self.covariance * f.transpose() + q;
        self.t_s = t_s;
    }

    /// Fuse a measurement `z = H x + noise` with diagonal noise standard deviations `sigma`.
    /// Returns the normalised innovation squared (for gating and consistency checks), or `None`
    /// when the innovation covariance is singular (the measurement is then ignored).
    fn update(&mut self, h: &Matrix3x6, z: &Vec3, sigma: &Vec3) -> Option<f64> {
        let r = Matrix3::from_diagonal(&sigma.map(|s| s * s));
        let innovation = z - h * self.state;
        let s = h * self.covariance * h.transpose() + r;
        let s_inv = s.try_inverse()?;
        let gain = self.covariance * h.transpose() * s_inv;
        self.state += gain * innovation;
        let i_kh = Matrix6::identity() - gain * h;
        self.covariance = i_kh * self.covariance * i_kh.transpose() + gain * r * gain.transpose();
        Some((innovation.transpose() * s_inv * innovation)[(0, 0)])
    }

    /// Fuse a position fix taken at the state's time (call `predict` first).
    pub fn update_position(&mut self, position_m: &Vec3, sigma_m: &Vec3) -> Option<f64> {
        let h = Matrix3x6::from_fn(|r, c| if r == c { 1.0 } else { 0.0 });
        self.update(&h, position_m, sigma_m)
    }

    /// Fuse a velocity fix taken at the state's time (call `predict` first).
    pub fn update_velocity(&mut self, velocity_m_s: &Vec3, sigma_m_s: &Vec3) -> Option<f64> {
        let h = Matrix3x6::from_fn(|r, c| if r + 3 == c { 1.0 } else { 0.0 });
        self.update(&h, velocity_m_s, sigma_m_s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    use proptest::prelude::RngExt;
    use proptest::test_runner::{RngAlgorithm, TestRng};

    /// Deterministic normal noise (proptest's seeded generator, Box-Muller) for the tests.
    struct Noise(TestRng);

    impl Noise {
        fn new(seed: u8) -> Self {
            Self(TestRng::from_seed(RngAlgorithm::ChaCha, &[seed; 32]))
        }

        fn normal(&mut self) -> f64 {
            // `random` is in [0, 1): 1 - it is in (0, 1], where the logarithm is finite.
            let (a, b): (f64, f64) = (1.0 - self.0.random::<f64>(), self.0.random());
            (-2.0 * a.ln()).sqrt() * (std::f64::consts::TAU * b).cos()
        }

        fn vec(&mut self, sigma: f64) -> Vec3 {
            Vec3::new(self.normal(), self.normal(), self.normal()) * sigma
        }
    }

    #[test]
    fn a_constant_velocity_walk_is_tracked_and_the_filter_is_consistent() {
        let mut noise = Noise::new(42);
        let sigma = 0.3; // RTK float
        let velocity = Vec3::new(1.2, -0.4, 0.05);
        let truth = |t: f64| Vec3::new(3.0, 4.0, 1.6) + velocity * t;
        let mut filter = KinematicFilter::new(
            0.0,
            truth(0.0) + noise.vec(sigma),
            Vec3::repeat(sigma),
            5.0,
            // Nearly the truth's own (zero) acceleration noise, so the filter's covariance can
            // be held to the actual error.
            1e-6,
        );
        let mut nis_sum = 0.0;
        let steps = 2_000;
        for k in 1..=steps {
            let t = k as f64 * 0.1;
            filter.predict(t);
            nis_sum += filter
                .update_position(&(truth(t) + noise.vec(sigma)), &Vec3::repeat(sigma))
                .expect("a regular innovation covariance");
        }
        let t = steps as f64 * 0.1;
        // The estimate beats a single fix, and the velocity is learnt, each within four of the
        // filter's own standard deviations.
        let p_sigma = filter.position_sigma_m();
        let v_sigma = (3..6)
            .map(|i| filter.covariance[(i, i)])
            .fold(0.0, f64::max)
            .sqrt();
        assert!(p_sigma < sigma, "{p_sigma}");
        assert!((filter.position_m() - truth(t)).norm() < 4.0 * p_sigma);
        assert!(
            (filter.velocity_m_s() - velocity).norm() < 4.0 * v_sigma && v_sigma < 0.5,
            "{:?} (sigma {v_sigma})",
            filter.velocity_m_s()
        );
        // Normalised innovation squared averages its 3 degrees of freedom when the model fits.
        let mean_nis = nis_sum / steps as f64;
        assert!((2.7..3.3).contains(&mean_nis), "mean NIS {mean_nis}");
    }

    #[test]
    fn the_covariance_matches_the_actual_error_over_independent_runs() {
        // 400 independent 3 s runs at 10 Hz: the mean of the final error's squared Mahalanobis
        // norm is its 6 degrees of freedom when the covariance is honest.
        let mut noise = Noise::new(7);
        let sigma = 0.3;
        let velocity = Vec3::new(0.8, 0.3, -0.1);
        let runs = 400;
        let mut nees_sum = 0.0;
        for _ in 0..runs {
            let start = noise.vec(10.0);
            let truth = |t: f64| start + velocity * t;
            let mut filter = KinematicFilter::new(
                0.0,
                truth(0.0) + noise.vec(sigma),
                Vec3::repeat(sigma),
                2.0,
                1e-9,
            );
            for k in 1..=30 {
                let t = k as f64 * 0.1;
                filter.predict(t);
                filter.update_position(&(truth(t) + noise.vec(sigma)), &Vec3::repeat(sigma));
            }
            let mut error = Vector6::zeros();
            error
                .fixed_rows_mut::<3>(0)
                .copy_from(&(filter.position_m() - truth(3.0)));
            error
                .fixed_rows_mut::<3>(3)
                .copy_from(&(filter.velocity_m_s() - velocity));
            let inverse = filter.covariance.try_inverse().expect("positive definite");
            nees_sum += (error.transpose() * inverse * error)[(0, 0)];
        }
        let mean = nees_sum / runs as f64;
        // (The true velocity lies well inside the 2 m/s prior; after 30 updates the data
        // dominate it.) Dropping the Joseph form's `K R K'` term, for one, gives about 26.
        assert!((4.8..7.2).contains(&mean), "mean NEES {mean}");
    }

    #[test]
    fn prediction_grows_the_uncertainty_and_a_velocity_fix_carries_the_position() {
        let mut filter = KinematicFilter::new(0.0, Vec3::zeros(), Vec3::repeat(0.02), 5.0, 0.5);
        let before = filter.position_sigma_m();
        filter.update_velocity(&Vec3::new(2.0, 0.0, 0.0), &Vec3::repeat(0.01));
        filter.predict(1.0);
        assert!(filter.position_sigma_m() > before);
        assert!(
            (filter.position_m().x - 2.0).abs() < 0.05,
            "{:?}",
            filter.position_m()
        );
        // A time in the past changes nothing.
        let snapshot = filter.clone();
        filter.predict(0.5);
        assert_eq!(filter, snapshot);
        // The covariance stays symmetric.
        let p = filter.covariance;
        assert!((p - p.transpose()).abs().max() < 1e-15);
    }
}
