// Trajectory ribbons (the live trail and a replay's ghost): camera-facing strips built on the
// CPU, alpha-blended over the scene, depth-tested but not depth-written.

struct RibbonIn {
    @location(0) position: vec3<f32>,
    @location(1) color: vec4<f32>,
};

struct RibbonOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) world: vec3<f32>,
    @location(1) color: vec4<f32>,
};

@vertex
fn vs_main(in: RibbonIn) -> RibbonOut {
    var out: RibbonOut;
    out.clip = globals.view_proj * vec4<f32>(in.position, 1.0);
    out.world = in.position;
    out.color = in.color;
    return out;
}

// Ribbons fade out within a few metres of the camera: a trail passing next to the FPV camera
// would otherwise sweep across the whole view.
const NEAR_FADE_M: vec2<f32> = vec2<f32>(1.0, 3.0);

@fragment
fn fs_main(in: RibbonOut) -> @location(0) vec4<f32> {
    let near = smoothstep(NEAR_FADE_M.x, NEAR_FADE_M.y, distance(in.world, globals.eye.xyz));
    return vec4<f32>(apply_fog(in.color.rgb, in.world), in.color.a * near);
}
