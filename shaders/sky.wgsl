// The sky behind everything: a full-screen triangle shaded by the view ray's direction: the
// horizon colour at and below the horizon (where the hazy ground fades into it), a gradient up
// to the zenith, and a soft glow around the sun.

@group(0) @binding(0) var<uniform> globals: Globals;

struct SkyOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) ndc: vec2<f32>,
};

@vertex
fn vs_sky(@builtin(vertex_index) i: u32) -> SkyOut {
    let x = f32((i << 1u) & 2u) * 2.0 - 1.0;
    let y = f32(i & 2u) * 2.0 - 1.0;
    var out: SkyOut;
    out.clip = vec4<f32>(x, y, 1.0, 1.0);
    out.ndc = vec2<f32>(x, y);
    return out;
}

@fragment
fn fs_sky(in: SkyOut) -> @location(0) vec4<f32> {
    let far = globals.inv_view_proj * vec4<f32>(in.ndc, 1.0, 1.0);
    let dir = normalize(far.xyz / far.w - globals.eye.xyz);
    let t = pow(clamp(dir.z, 0.0, 1.0), 0.55);
    var c = mix(globals.sky_horizon.rgb, globals.sky_zenith.rgb * 0.9, t);
    // Sun glow: a wide faint halo and a tighter bright one (no disc: the sun is high).
    let s = max(dot(dir, globals.sun_dir.xyz), 0.0);
    let s2 = s * s;
    let s8 = s2 * s2 * s2 * s2;
    let glow = 0.10 * s8 + 0.35 * s8 * s8 * s8 * s8;
    c = c + vec3<f32>(1.0, 0.92, 0.78) * glow;
    return vec4<f32>(c, 1.0);
}
