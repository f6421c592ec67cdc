// The blit of the offscreen target into egui's frame. It dims what the shot's crop leaves out
// here, where every pixel is touched anyway, rather than in egui's pass over it.

@group(0) @binding(0) var frame: texture_2d<f32>;
@group(0) @binding(1) var frame_sampler: sampler;

struct Keep {
    // The kept rectangle, as fractions of the frame: left, top, right, bottom.
    rect_uv: vec4<f32>,
    // x: the gain on the sRGB-encoded colour outside it.
    outside_gain: vec4<f32>,
};
@group(0) @binding(2) var<uniform> keep: Keep;

struct BlitOut {
    @builtin(position) position: vec4<f32>,
    @location(0) uv: vec2<f32>,
};

// One triangle that covers the viewport.
@vertex
fn vs_blit(@builtin(vertex_index) index: u32) -> BlitOut {
    let x = f32((index << 1u) & 2u);
    let y = f32(index & 2u);
    var out: BlitOut;
    out.position = vec4<f32>(x * 2.0 - 1.0, 1.0 - y * 2.0, 0.0, 1.0);
    out.uv = vec2<f32>(x, y);
    return out;
}

// The frame's sRGB-encoded colour at `uv`, dimmed outside the kept rectangle.
fn kept(uv: vec2<f32>) -> vec4<f32> {
    let c = textureSample(frame, frame_sampler, uv);
    let inside = all(uv >= keep.rect_uv.xy) && all(uv <= keep.rect_uv.zw);
    let gain = select(keep.outside_gain.x, 1.0, inside);
    return vec4<f32>(c.rgb * gain, c.a);
}

// The offscreen frame holds sRGB-encoded values, as egui's colours are.
@fragment
fn fs_blit(in: BlitOut) -> @location(0) vec4<f32> {
    return kept(in.uv);
}

// For an sRGB target, which encodes what it is given: decode first.
@fragment
fn fs_blit_srgb(in: BlitOut) -> @location(0) vec4<f32> {
    let c = kept(in.uv);
    let low = c.rgb / 12.92;
    let high = pow((c.rgb + 0.055) / 1.055, vec3<f32>(2.4));
    return vec4<f32>(select(high, low, c.rgb <= vec3<f32>(0.04045)), c.a);
}
