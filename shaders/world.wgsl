// Opaque geometry: the static world (ground, gates, posts, obstacles, start pad, bounds poles,
// gate numbers) and the drone. Lambert lighting from one sun plus sky ambient, a procedural
// ground grid, per-gate colours from the globals, and spinning rotor blades.

struct Object {
    // Model → world.
    model: mat4x4<f32>,
    // Rotor hubs in model space (xyz) and the blade angle about model z, rad (w).
    rotors: array<vec4<f32>, 4>,
};

@group(1) @binding(0) var<uniform> object: Object;

// Tag layout (must match `render::mesh::Tag`): high byte = kind, low byte = index.
const KIND_MASK: u32 = 0xff00u;
const KIND_GROUND: u32 = 0x0100u;
const KIND_EMISSIVE: u32 = 0x0200u;
const KIND_GATE: u32 = 0x0300u;
const KIND_ROTOR: u32 = 0x0400u;

struct VertexIn {
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) color: vec3<f32>,
    @location(3) tag: u32,
};

struct VertexOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) world: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) color: vec3<f32>,
    @location(3) @interpolate(flat) tag: u32,
};

fn rotate_z(v: vec3<f32>, angle: f32) -> vec3<f32> {
    let c = cos(angle);
    let s = sin(angle);
    return vec3<f32>(c * v.x - s * v.y, s * v.x + c * v.y, v.z);
}

@vertex
fn vs_main(in: VertexIn) -> VertexOut {
    var p = in.position;
    var n = in.normal;
    if (in.tag & KIND_MASK) == KIND_ROTOR {
        let rotor = object.rotors[in.tag & 3u];
        p = rotor.xyz + rotate_z(p - rotor.xyz, rotor.w);
        n = rotate_z(n, rotor.w);
    }
    let world = object.model * vec4<f32>(p, 1.0);
    var out: VertexOut;
    out.clip = globals.view_proj * world;
    out.world = world.xyz;
    out.normal = (object.model * vec4<f32>(n, 0.0)).xyz;
    out.color = in.color;
    out.tag = in.tag;
    return out;
}

// 1 on a grid line of the given spacing, 0 between lines; anti-aliased by the screen-space
// footprint `fw` of one pixel (fwidth of the coordinate, m) and faded out where lines get
// denser than a few pixels.
fn grid_line(coord: vec2<f32>, fw: vec2<f32>, spacing_m: f32, width_px: f32) -> f32 {
    let c = coord / spacing_m;
    let w = max(fw / spacing_m, vec2<f32>(1e-5));
    let d = abs(fract(c - 0.5) - 0.5) / w;
    let line = 1.0 - min(min(d.x, d.y) / width_px, 1.0);
    let density = max(w.x, w.y);
    return line * (1.0 - smoothstep(0.15, 0.5, density));
}

fn ground_color(xy: vec2<f32>) -> vec3<f32> {
    let inside = all(xy >= globals.bounds_min.xy) && all(xy <= globals.bounds_max.xy);
    let tile = (i32(floor(xy.x / 5.0)) + i32(floor(xy.y / 5.0))) & 1;
    var base = select(vec3<f32>(0.12, 0.17, 0.10), vec3<f32>(0.16, 0.22, 0.14), inside);
    base = base * select(1.0, 0.85, tile == 1);
    let fw = fwidth(xy);
    let fine = grid_line(xy, fw, 1.0, 1.0);
    let coarse = grid_line(xy, fw, 5.0, 1.5);
    var c = mix(base, base * 1.9, max(fine * 0.5, coarse));
    // The arena's edge as a painted orange line.
    let edge = min(
        min(abs(xy.x - globals.bounds_min.x), abs(xy.x - globals.bounds_max.x)),
        min(abs(xy.y - globals.bounds_min.y), abs(xy.y - globals.bounds_max.y)),
    );
    let on_edge = edge < 0.12 && all(xy >= globals.bounds_min.xy - 0.12) && all(xy <= globals.bounds_max.xy + 0.12);
    c = select(c, vec3<f32>(0.9, 0.35, 0.05), on_edge);
    return c;
}

@fragment
fn fs_main(in: VertexOut) -> @location(0) vec4<f32> {
    // Derivatives need uniform control flow: the ground pattern is computed for every fragment.
    let ground = ground_color(in.world.xy);
    let kind = in.tag & KIND_MASK;
    var base = in.color;
    var emission = 0.0;
    if kind == KIND_GROUND {
        base = ground;
    } else if kind == KIND_EMISSIVE {
        emission = 1.0;
    } else if kind == KIND_GATE {
        let g = globals.gate_colors[in.tag & 0xffu];
        base = g.rgb;
        emission = g.a;
    }
    let n = normalize(in.normal);
    let sun = globals.sun_dir.xyz;
    let diffuse = max(dot(n, sun), 0.0);
    let sky = 0.35 + 0.15 * n.z;
    let lit = base * (sky + 0.8 * diffuse);
    let color = mix(lit, base, emission);
    return vec4<f32>(apply_fog(color, in.world), 1.0);
}
