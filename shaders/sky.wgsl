// The sky: one full-screen triangle drawn after the opaque geometry at the far plane (depth 1,
// compare LessEqual), so it only shades pixels nothing else covered.

struct SkyOut {
    @builtin(position) clip: vec4<f32>,
    // The pixel's points on the near and far planes, homogeneous world coordinates: linear in
    // screen space, so the vertex stage computes them and the fragment stage only divides.
    @location(0) near: vec4<f32>,
    @location(1) far: vec4<f32>,
};

@vertex
fn vs_main(@builtin(vertex_index) index: u32) -> SkyOut {
    let uv = vec2<f32>(f32((index << 1u) & 2u), f32(index & 2u));
    let ndc = uv * 2.0 - 1.0;
    var out: SkyOut;
    out.clip = vec4<f32>(ndc, 1.0, 1.0);
    out.near = globals.inv_view_proj * vec4<f32>(ndc, 0.0, 1.0);
    out.far = globals.inv_view_proj * vec4<f32>(ndc, 1.0, 1.0);
    return out;
}

@fragment
fn fs_main(in: SkyOut) -> @location(0) vec4<f32> {
    let dir = normalize(in.far.xyz / in.far.w - in.near.xyz / in.near.w);
    let up = clamp(dir.z, 0.0, 1.0);
    var c = mix(globals.sky_horizon.rgb, globals.sky_zenith.rgb, sqrt(up));
    let sun = max(dot(dir, globals.sun_dir.xyz), 0.0);
    c = c + vec3<f32>(1.0, 0.9, 0.7) * (smoothstep(0.9995, 0.9998, sun) + 0.25 * pow(sun, 64.0));
    return vec4<f32>(c, 1.0);
}
