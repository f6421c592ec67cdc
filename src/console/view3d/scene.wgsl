// The 3D viewport's scene: flat-coloured lines and triangles through one clip matrix, drawn
// into the offscreen target.

struct Uniforms {
    clip_from_world: mat4x4<f32>,
};

@group(0) @binding(0) var<uniform> uniforms: Uniforms;

struct SceneOut {
    @builtin(position) position: vec4<f32>,
    @location(0) colour: vec4<f32>,
};

@vertex
fn vs_scene(@location(0) position_m: vec3<f32>, @location(1) colour: vec4<f32>) -> SceneOut {
    var out: SceneOut;
    out.position = uniforms.clip_from_world * vec4<f32>(position_m, 1.0);
    out.colour = colour;
    return out;
}

@fragment
fn fs_scene(in: SceneOut) -> @location(0) vec4<f32> {
    return in.colour;
}
