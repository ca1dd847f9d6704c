// Per-frame data shared by every GazeRace pipeline. The renderer prepends this file to each
// shader (see `render::shader_source`), so the layout lives in one place; it must match
// `render::renderer::Globals` field for field.

struct Globals {
    // World → clip (wgpu depth range 0..1).
    view_proj: mat4x4<f32>,
    // Clip → world, used by the sky to rebuild view rays.
    inv_view_proj: mat4x4<f32>,
    // Camera position, m (w unused).
    eye: vec4<f32>,
    // Unit vector towards the sun (w unused).
    sun_dir: vec4<f32>,
    // Arena bounds, m (w unused).
    bounds_min: vec4<f32>,
    bounds_max: vec4<f32>,
    // x: fog start, m; y: fog end, m; z: ground height, m.
    fog: vec4<f32>,
    // Linear colours of the sky at the horizon and at the zenith.
    sky_horizon: vec4<f32>,
    sky_zenith: vec4<f32>,
    // x: 1 for an orthographic camera (no fog), else 0.
    flags: vec4<f32>,
    // Per-gate colour (rgb, linear) and emission (a, 0..1), indexed by the gate tag.
    gate_colors: array<vec4<f32>, 64>,
};

@group(0) @binding(0) var<uniform> globals: Globals;

// Fades a colour into the horizon colour with distance from the camera.
fn apply_fog(color: vec3<f32>, world: vec3<f32>) -> vec3<f32> {
    let dist = distance(world, globals.eye.xyz);
    let f = smoothstep(globals.fog.x, globals.fog.y, dist) * (1.0 - globals.flags.x);
    return mix(color, globals.sky_horizon.rgb, f);
}
