//! A brute-force search for over-the-shoulder poses, written without the composer's closed form:
//! for each pitch and depth it scans the yaw, finds where the other subject's screen x crosses its
//! target by bisection, and checks every rule there with a safety margin. When it finds a pose,
//! an exact one exists nearby, so a composer that reports the shot impossible gave up too early.

use cinepilot::core::geometry::Vec3;

/// Everything the search needs, in the test's own terms.
pub struct Oracle {
    pub primary_eye_m: Vec3,
    pub other_eye_m: Vec3,
    /// Safety spheres: centre and radius.
    pub spheres: [(Vec3, f64); 2],
    /// Unit normal of the line of action into the side the camera must be on, and a point of it.
    pub into_side: Vec3,
    pub line_point_m: Vec3,
    pub aspect: f64,
    pub tan_half_h_max: f64,
    /// Primary depth that gives the shot size uncropped, and the deepest allowed.
    pub desired_depth_m: f64,
    pub max_depth_m: f64,
    /// Primary's screen target `(x, y)` and the other subject's screen x, for the other on the
    /// right; mirrored for the other on the left.
    pub primary_target: (f64, f64),
    pub other_x: f64,
    /// The other subject's allowed screen y, `[top, bottom]`.
    pub other_y: [f64; 2],
}

/// How far inside every limit a found pose must be: screen units and metres.
const SCREEN_MARGIN: f64 = 0.01;
const METRE_MARGIN_M: f64 = 0.02;

/// Camera basis `(f, r, u)` for yaw and pitch (radians), up = +z.
fn basis(yaw: f64, pitch: f64) -> (Vec3, Vec3, Vec3) {
    let f = Vec3::new(
        pitch.cos() * yaw.cos(),
        pitch.cos() * yaw.sin(),
        pitch.sin(),
    );
    let r = f.cross(&Vec3::z()).normalize();
    (f, r, r.cross(&f))
}

/// One candidate pose: camera position and the other subject's `(x, y, z_c)`.
struct Candidate {
    camera_m: Vec3,
    other: (f64, f64, f64),
}

impl Oracle {
    fn candidate(&self, yaw: f64, pitch: f64, depth_m: f64, target: (f64, f64)) -> Candidate {
        let (f, r, u) = basis(yaw, pitch);
        let th = self.tan_half_h_max * self.desired_depth_m / depth_m;
        let tv = th / self.aspect;
        let (x, y) = target;
        let camera_m = self.primary_eye_m
            - ((2.0 * x - 1.0) * th * depth_m * r
                + (1.0 - 2.0 * y) * tv * depth_m * u
                + depth_m * f);
        let d = self.other_eye_m - camera_m;
        let (xc, yc, zc) = (d.dot(&r), d.dot(&u), d.dot(&f));
        Candidate {
            camera_m,
            other: (0.5 + 0.5 * xc / zc / th, 0.5 - 0.5 * yc / zc / tv, zc),
        }
    }

    fn acceptable(&self, c: &Candidate, depth_m: f64) -> bool {
        let (_, y, z) = c.other;
        let distance = (self.other_eye_m - c.camera_m).norm();
        let [top, bottom] = self.other_y;
        z > 0.1 * distance
            && z < depth_m
            && y >= top + SCREEN_MARGIN
            && y <= bottom - SCREEN_MARGIN
            && self
                .spheres
                .iter()
                .all(|(centre, r)| (c.camera_m - centre).norm() >= r + METRE_MARGIN_M)
            && (c.camera_m - self.line_point_m).dot(&self.into_side) >= METRE_MARGIN_M
    }

    /// A pose at one of `pitches_deg` that passes every rule with margin, as (pitch, camera).
    pub fn find(&self, pitches_deg: &[f64]) -> Option<(f64, Vec3)> {
        let (x, y) = self.primary_target;
        let assignments = [((x, y), self.other_x), ((1.0 - x, y), 1.0 - self.other_x)];
        for &pitch_deg in pitches_deg {
            let pitch = pitch_deg.to_radians();
            let mut depth = self.desired_depth_m;
            while depth <= self.max_depth_m {
                for (target, other_x) in assignments {
                    let miss = |yaw: f64| {
                        let c = self.candidate(yaw, pitch, depth, target);
                        (c.other.2 > 0.0).then_some(c.other.0 - other_x)
                    };
                    let steps = 360;
                    let yaw_at = |k: i32| f64::from(k) * std::f64::consts::TAU / f64::from(steps);
                    for k in 0..steps {
                        let (a, b) = (yaw_at(k), yaw_at(k + 1));
                        let (Some(ma), Some(mb)) = (miss(a), miss(b)) else {
                            continue;
                        };
                        // A crossing, not a jump through infinity.
                        if ma.signum() == mb.signum() || ma.abs() > 0.5 || mb.abs() > 0.5 {
                            continue;
                        }
                        let (mut lo, mut hi, mut mlo) = (a, b, ma);
                        for _ in 0..50 {
                            let mid = 0.5 * (lo + hi);
                            match miss(mid) {
                                Some(m) if m.signum() == mlo.signum() => {
                                    lo = mid;
                                    mlo = m;
                                }
                                _ => hi = mid,
                            }
                        }
                        let c = self.candidate(0.5 * (lo + hi), pitch, depth, target);
                        if (c.other.0 - other_x).abs() < 1e-6 && self.acceptable(&c, depth) {
                            return Some((pitch_deg, c.camera_m));
                        }
                    }
                }
                depth *= 1.03;
            }
        }
        None
    }
}
