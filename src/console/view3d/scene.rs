//! The 3D scene as draw lists: plain vertex arrays (world position, colour) that the GPU side
//! uploads as they are. Owns the meshes of the ground grid, the subjects (body, head, gaze), the
//! translucent safety spheres, the line of action, the geofence, the drone and the planned and
//! flown paths. Pure: no GPU, no clock, no UI, so it is benchmarked on its own
//! (`benches/console.rs`).

use std::f64::consts::TAU;

use crate::core::flight::profile::Geofence;
use crate::core::geometry::Vec3;
use crate::core::model::{CameraPose, Scene};

/// One vertex: world position (ENU metres, as `f32`) and an sRGB colour with alpha.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct Vertex {
    pub position_m: [f32; 3],
    pub colour: [f32; 4],
}

/// What the GPU draws, in this order: opaque triangles, lines, then translucent triangles (depth
/// tested, not written), so the paths and the subjects show through the spheres. Each sphere is
/// tinted once, not twice: from outside, its near side (`translucent`, back faces culled); from
/// inside, its inner side (`enclosing`, front faces culled).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct DrawLists {
    pub solids: Vec<Vertex>,
    /// Pairs of vertices, one segment each.
    pub lines: Vec<Vertex>,
    /// The spheres the viewer is outside of, their faces wound counter-clockwise seen from
    /// outside.
    pub translucent: Vec<Vertex>,
    /// The spheres the viewer is inside, wound as `translucent`.
    pub enclosing: Vec<Vertex>,
}

impl DrawLists {
    /// The lists in the order they are drawn: solids, lines, translucent, enclosing.
    pub fn in_draw_order(&self) -> [&[Vertex]; 4] {
        [
            &self.solids,
            &self.lines,
            &self.translucent,
            &self.enclosing,
        ]
    }
}

/// Colours as `[r, g, b, a]` in sRGB, 0 to 1.
pub type Rgba = [f32; 4];

/// One colour per subject, in scene order (the map uses the same).
pub const SUBJECT_RGBA: [Rgba; 2] = [[0.90, 0.47, 0.24, 1.0], [0.27, 0.59, 0.90, 1.0]];
const GRID: Rgba = [0.30, 0.32, 0.34, 1.0];
const GRID_AXIS: Rgba = [0.45, 0.47, 0.50, 1.0];
const LINE_OF_ACTION: Rgba = [0.85, 0.85, 0.85, 1.0];
const PREVIEW: Rgba = [0.98, 0.86, 0.31, 1.0];
const FLOWN: Rgba = [0.47, 0.86, 0.47, 1.0];
const DRONE: Rgba = [0.95, 0.95, 0.95, 1.0];
const FENCE: Rgba = [0.90, 0.25, 0.20, 1.0];
/// Opacity of the safety spheres (one side of each is drawn).
const SPHERE_ALPHA: f32 = 0.28;
/// Half the side of the ground grid, metres, and its spacing.
const GRID_HALF_M: f64 = 30.0;
const GRID_STEP_M: f64 = 1.0;
/// Subdivisions of the round meshes.
const SPHERE_RINGS: usize = 12;
const SPHERE_SEGMENTS: usize = 24;
const FENCE_SEGMENTS: usize = 96;

/// Which layers to draw (the console's overlay toggles).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Layers {
    pub grid: bool,
    pub spheres: bool,
    pub line_of_action: bool,
    pub paths: bool,
    pub geofence: bool,
}

impl Default for Layers {
    fn default() -> Self {
        Layers {
            grid: true,
            spheres: true,
            line_of_action: true,
            paths: true,
            geofence: true,
        }
    }
}

/// Everything the 3D view shows.
#[derive(Clone, Copy, Debug)]
pub struct SceneInput<'a> {
    pub scene: &'a Scene,
    /// The previewed (or flying) move's camera positions.
    pub planned_m: &'a [Vec3],
    /// Where the vehicle has been.
    pub flown_m: &'a [Vec3],
    /// The drone's camera now, drawn as a drone with its view direction.
    pub drone: Option<&'a CameraPose>,
    /// The preview's virtual camera at the timeline's time.
    pub virtual_camera: Option<&'a CameraPose>,
    pub geofence: Option<&'a Geofence>,
    pub layers: Layers,
    /// Where the view is seen from, which decides which side of each sphere is drawn.
    pub viewer_m: Vec3,
}

/// The draw lists of `input`.
pub fn build(input: &SceneInput) -> DrawLists {
    let mut out = DrawLists::default();
    let centre = (input.scene.subjects[0].position_m + input.scene.subjects[1].position_m) / 2.0;
    if input.layers.grid {
        grid(&mut out.lines, &centre);
    }
    for (subject, colour) in input.scene.subjects.iter().zip(SUBJECT_RGBA) {
        let ground = subject.ground_z_m();
        let head_m = subject.head_height_m();
        let eye = subject.position_m;
        let shoulder = Vec3::new(eye.x, eye.y, eye.z - 0.75 * head_m);
        let body_radius_m = 0.6 * head_m;
        let foot = Vec3::new(eye.x, eye.y, ground);
        cylinder(
            &mut out.solids,
            &foot,
            &shoulder,
            body_radius_m,
            shade(colour, 0.75),
        );
        sphere(&mut out.solids, &eye, 0.5 * head_m, colour);
        // The gaze: a line from the face, with a short tick across it at the end.
        let tip = eye + subject.gaze * 0.8;
        segment(&mut out.lines, &eye, &tip, colour);
        let across = Vec3::new(-subject.gaze.y, subject.gaze.x, 0.0) * 0.08;
        segment(
            &mut out.lines,
            &(tip - subject.gaze * 0.15 + across),
            &tip,
            colour,
        );
        segment(
            &mut out.lines,
            &(tip - subject.gaze * 0.15 - across),
            &tip,
            colour,
        );
        if input.layers.spheres {
            let mut tint = colour;
            tint[3] = SPHERE_ALPHA;
            let inside = (input.viewer_m - eye).norm() < subject.d_min_m;
            let list = if inside {
                &mut out.enclosing
            } else {
                &mut out.translucent
            };
            sphere(list, &eye, subject.d_min_m, tint);
            circle(
                &mut out.lines,
                &eye,
                subject.d_min_m,
                colour,
                SPHERE_SEGMENTS * 2,
            );
        }
    }
    if input.layers.line_of_action {
        line_of_action(&mut out.lines, input.scene);
    }
    if input.layers.geofence
        && let Some(fence) = input.geofence
    {
        let (r, segments) = (fence.max_distance_m, FENCE_SEGMENTS);
        let floor = Vec3::new(0.0, 0.0, fence.min_altitude_m.max(0.0));
        let ceiling = Vec3::new(0.0, 0.0, fence.max_altitude_m);
        circle(&mut out.lines, &floor, r, FENCE, segments);
        circle(&mut out.lines, &ceiling, r, FENCE, segments);
    }
    if input.layers.paths {
        polyline(&mut out.lines, input.planned_m, PREVIEW);
        polyline(&mut out.lines, input.flown_m, FLOWN);
    }
    if let Some(pose) = input.virtual_camera {
        drone(&mut out.lines, pose, PREVIEW);
    }
    if let Some(pose) = input.drone {
        drone(&mut out.lines, pose, DRONE);
    }
    out
}

fn v(p: &Vec3, colour: Rgba) -> Vertex {
    Vertex {
        position_m: [p.x as f32, p.y as f32, p.z as f32],
        colour,
    }
}

fn shade(c: Rgba, factor: f32) -> Rgba {
    [c[0] * factor, c[1] * factor, c[2] * factor, c[3]]
}

fn segment(lines: &mut Vec<Vertex>, a: &Vec3, b: &Vec3, colour: Rgba) {
    lines.push(v(a, colour));
    lines.push(v(b, colour));
}

fn polyline(lines: &mut Vec<Vertex>, points: &[Vec3], colour: Rgba) {
    for pair in points.windows(2) {
        segment(lines, &pair[0], &pair[1], colour);
    }
}

/// A horizontal circle.
fn circle(lines: &mut Vec<Vertex>, centre: &Vec3, radius_m: f64, colour: Rgba, segments: usize) {
    let at = |i: usize| {
        let a = TAU * i as f64 / segments as f64;
        centre + Vec3::new(a.cos(), a.sin(), 0.0) * radius_m
    };
    for i in 0..segments {
        segment(lines, &at(i), &at(i + 1), colour);
    }
}

/// The ground grid around `centre`, on the ground plane `z = 0`, every metre.
fn grid(lines: &mut Vec<Vertex>, centre: &Vec3) {
    let (cx, cy) = (
        (centre.x / GRID_STEP_M).round() * GRID_STEP_M,
        (centre.y / GRID_STEP_M).round() * GRID_STEP_M,
    );
    let steps = (2.0 * GRID_HALF_M / GRID_STEP_M) as i32;
    for i in 0..=steps {
        let offset = -GRID_HALF_M + f64::from(i) * GRID_STEP_M;
        let colour = if i % 5 == 0 { GRID_AXIS } else { GRID };
        let (x, y) = (cx + offset, cy + offset);
        segment(
            lines,
            &Vec3::new(x, cy - GRID_HALF_M, 0.0),
            &Vec3::new(x, cy + GRID_HALF_M, 0.0),
            colour,
        );
        segment(
            lines,
            &Vec3::new(cx - GRID_HALF_M, y, 0.0),
            &Vec3::new(cx + GRID_HALF_M, y, 0.0),
            colour,
        );
    }
}

/// The line of action through both subjects' feet, drawn well past them.
fn line_of_action(lines: &mut Vec<Vertex>, scene: &Scene) {
    let [a, b] = &scene.subjects;
    let ground = |p: &Vec3| Vec3::new(p.x, p.y, 0.02);
    let (pa, pb) = (ground(&a.position_m), ground(&b.position_m));
    let Some(along) = (pb - pa).try_normalize(1e-9) else {
        return;
    };
    let reach_m = GRID_HALF_M;
    segment(
        lines,
        &(pa - along * reach_m),
        &(pb + along * reach_m),
        LINE_OF_ACTION,
    );
}

/// A drone: four arms in an X around the camera position, and its view direction.
fn drone(lines: &mut Vec<Vertex>, pose: &CameraPose, colour: Rgba) {
    let c = pose.look_from_m;
    let arm_m = 0.25;
    for k in 0..4 {
        let a = TAU * (k as f64 + 0.5) / 4.0;
        let tip = c + Vec3::new(a.cos(), a.sin(), 0.0) * arm_m;
        segment(lines, &c, &tip, colour);
        circle(lines, &tip, 0.1, colour, 12);
    }
    if let Some(dir) = (pose.look_at_m - pose.look_from_m).try_normalize(1e-9) {
        segment(lines, &c, &(c + dir * 1.5), colour);
    }
}

/// A UV sphere as triangles.
fn sphere(tris: &mut Vec<Vertex>, centre: &Vec3, radius_m: f64, colour: Rgba) {
    let point = |ring: usize, seg: usize| {
        let polar = std::f64::consts::PI * ring as f64 / SPHERE_RINGS as f64;
        let azimuth = TAU * seg as f64 / SPHERE_SEGMENTS as f64;
        centre
            + Vec3::new(
                polar.sin() * azimuth.cos(),
                polar.sin() * azimuth.sin(),
                polar.cos(),
            ) * radius_m
    };
    for ring in 0..SPHERE_RINGS {
        for seg in 0..SPHERE_SEGMENTS {
            let (p00, p01) = (point(ring, seg), point(ring, seg + 1));
            let (p10, p11) = (point(ring + 1, seg), point(ring + 1, seg + 1));
            // A light from above-east, so the round shapes read as round.
            let normal = (p00 + p11) / 2.0 - centre;
            let lit = light(&normal, colour);
            tris.extend([p00, p10, p11, p00, p11, p01].iter().map(|p| v(p, lit)));
        }
    }
}

/// A vertical cylinder (the body) as triangles, with a flat top.
fn cylinder(tris: &mut Vec<Vertex>, bottom: &Vec3, top: &Vec3, radius_m: f64, colour: Rgba) {
    let rim = |seg: usize, z: &Vec3| {
        let a = TAU * seg as f64 / SPHERE_SEGMENTS as f64;
        z + Vec3::new(a.cos(), a.sin(), 0.0) * radius_m
    };
    for seg in 0..SPHERE_SEGMENTS {
        let (b0, b1, t0, t1) = (
            rim(seg, bottom),
            rim(seg + 1, bottom),
            rim(seg, top),
            rim(seg + 1, top),
        );
        let normal = (b0 + b1) / 2.0 - bottom;
        let lit = light(&normal, colour);
        tris.extend([b0, b1, t1, b0, t1, t0].iter().map(|p| v(p, lit)));
        tris.extend(
            [*top, t0, t1]
                .iter()
                .map(|p| v(p, light(&Vec3::z(), colour))),
        );
    }
}

/// Lambert shading from a fixed light, half ambient.
fn light(normal: &Vec3, colour: Rgba) -> Rgba {
    let sun = Vec3::new(0.4, -0.3, 0.87).normalize();
    let n = normal.try_normalize(1e-12).unwrap_or_else(Vec3::z);
    let k = (0.55 + 0.45 * n.dot(&sun).max(0.0)) as f32;
    shade(colour, k)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::model::{CameraIntrinsics, Subject};

    fn scene() -> Scene {
        let subject = |name: &str, x: f64| Subject {
            name: name.into(),
            position_m: Vec3::new(x, 0.0, 1.6),
            gaze: Vec3::new(-x.signum(), 0.0, 0.0),
            height_m: 1.7,
            d_min_m: 1.0,
        };
        Scene {
            camera: CameraIntrinsics {
                fov_max_rad: 1.6,
                aspect: 16.0 / 9.0,
            },
            subjects: [subject("A", -1.0), subject("B", 1.0)],
        }
    }

    #[test]
    fn lines_come_in_pairs_and_layers_switch_off() {
        let scene = scene();
        let path = [Vec3::new(0.0, -5.0, 2.0), Vec3::new(1.0, -5.0, 2.0)];
        let mut input = SceneInput {
            scene: &scene,
            planned_m: &path,
            flown_m: &[],
            drone: None,
            virtual_camera: None,
            geofence: None,
            layers: Layers::default(),
            viewer_m: Vec3::new(0.0, -10.0, 2.0),
        };
        let all = build(&input);
        assert_eq!(all.lines.len() % 2, 0);
        assert_eq!(all.solids.len() % 3, 0);
        assert_eq!(all.translucent.len() % 3, 0);
        assert!(!all.translucent.is_empty());
        input.layers = Layers {
            grid: false,
            spheres: false,
            line_of_action: false,
            paths: false,
            geofence: false,
        };
        let bare = build(&input);
        assert!(bare.translucent.is_empty() && bare.enclosing.is_empty());
        assert!(bare.lines.len() < all.lines.len());
        assert_eq!(bare.solids, all.solids);
    }

    /// The scene alone, seen from `viewer_m`.
    fn scene_only(scene: &Scene, viewer_m: Vec3) -> SceneInput<'_> {
        SceneInput {
            scene,
            planned_m: &[],
            flown_m: &[],
            drone: None,
            virtual_camera: None,
            geofence: None,
            layers: Layers::default(),
            viewer_m,
        }
    }

    #[test]
    fn spheres_have_the_safety_radius() {
        let scene = scene();
        let input = scene_only(&scene, Vec3::new(0.0, -10.0, 2.0));
        let lists = build(&input);
        // Each vertex lies on the sphere of the subject whose colour it has.
        assert!(!lists.translucent.is_empty() && lists.enclosing.is_empty());
        for v in &lists.translucent {
            let p = Vec3::new(
                f64::from(v.position_m[0]),
                f64::from(v.position_m[1]),
                f64::from(v.position_m[2]),
            );
            let i = usize::from(v.colour[2] > v.colour[0]);
            let d = (p - scene.subjects[i].position_m).norm();
            assert!((d - 1.0).abs() < 1e-5, "{d}");
        }
    }

    #[test]
    fn a_sphere_around_the_viewer_is_drawn_from_inside_and_faces_outward() {
        let scene = scene();
        let input = scene_only(
            &scene,
            scene.subjects[0].position_m + Vec3::new(0.3, 0.0, 0.0),
        );
        let lists = build(&input);
        assert!(!lists.enclosing.is_empty() && !lists.translucent.is_empty());
        // Both lists are wound counter-clockwise seen from outside: each triangle's normal
        // points away from its sphere's centre.
        for (list, centre) in [
            (&lists.enclosing, scene.subjects[0].position_m),
            (&lists.translucent, scene.subjects[1].position_m),
        ] {
            for t in list.chunks(3) {
                let p = t.iter().map(|v| {
                    let [x, y, z] = v.position_m.map(f64::from);
                    Vec3::new(x, y, z)
                });
                let [a, b, c]: [Vec3; 3] = p.collect::<Vec<_>>().try_into().expect("3");
                let normal = (b - a).cross(&(c - a));
                if normal.norm() > 1e-9 {
                    assert!(normal.dot(&((a + b + c) / 3.0 - centre)) > 0.0);
                }
            }
        }
    }
}
