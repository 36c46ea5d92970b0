// The sky behind everything above the horizon, shaded by the view ray's direction: the horizon
// colour at the horizon (where the hazy ground fades into it), a gradient up to the zenith, and
// a soft glow around the sun.

@group(0) @binding(0) var<uniform> globals: Globals;

struct SkyOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) ndc: vec2<f32>,
};

// Linear in the NDC position `p` and of the sign of the view ray's height: positive where the
// ray through `p` points above the horizon (the far-plane point is higher than the eye).
fn above_horizon(p: vec2<f32>) -> f32 {
    let far = globals.inv_view_proj * vec4<f32>(p, 1.0, 1.0);
    let centre_w = (globals.inv_view_proj * vec4<f32>(0.0, 0.0, 1.0, 1.0)).w;
    return (far.z - globals.eye.z * far.w) * sign(centre_w);
}

// Only the part of the screen above the horizon: below it the ground fades into the horizon
// colour, which is what the colour pass clears to, so drawing the sky there too would only
// depth-test every sample of the ground (lavapipe: a tenth of the frame). `above_horizon` is
// linear, a x + b y + c, so that part is a half-plane of the screen: drawn as a quad (vertex
// `i` of two triangles) that stands on the horizon line and reaches past the screen, or as the
// whole screen / nothing when the horizon is out of sight (looking straight up or down).
@vertex
fn vs_sky(@builtin(vertex_index) i: u32) -> SkyOut {
    let c = above_horizon(vec2<f32>(0.0, 0.0));
    let ab = vec2<f32>(above_horizon(vec2<f32>(1.0, 0.0)), above_horizon(vec2<f32>(0.0, 1.0))) - c;
    let len = length(ab);
    var p: vec2<f32>;
    // Quad corners (0, 1, 2), (1, 2, 3): 0 and 1 on the horizon, 2 and 3 above them.
    let k = select(i - 2u, i, i < 3u);
    if (len <= 1e-6 * abs(c)) {
        // No horizon on screen: all sky (a full-screen triangle) or none.
        let x = f32((k << 1u) & 2u) * 2.0 - 1.0;
        let y = f32(k & 2u) * 2.0 - 1.0;
        p = select(vec2<f32>(0.0, 0.0), vec2<f32>(x, y), c > 0.0 && k < 3u);
    } else {
        let up = ab / len;
        let along = vec2<f32>(-up.y, up.x);
        // The point of the horizon line nearest the screen's centre, and how far the quad must
        // reach from it to cover the screen (a circle of radius sqrt 2).
        let foot = -c / len * up;
        let reach = abs(c) / len + 2.0;
        let side = select(-reach, reach, (k & 1u) == 1u);
        let height = select(0.0, 2.0 * reach, k >= 2u);
        p = foot + along * side + up * height;
    }
    var out: SkyOut;
    out.clip = vec4<f32>(p, 1.0, 1.0);
    out.ndc = p;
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
