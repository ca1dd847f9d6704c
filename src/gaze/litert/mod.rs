//! LiteRT, the runtime MediaPipe itself runs its models on (TensorFlow Lite's successor, with
//! XNNPACK on the CPU), behind the [`Engine`] seam. It runs the original `.tflite` files from
//! the `mediapipe==0.10.21` wheel with no conversion.
//!
//! The library is the `libLiteRt.so` of the PyPI wheel `ai-edge-litert` (2.x), loaded at run
//! time through its C API (`litert/c/*.h` in google-ai-edge/LiteRT): nothing is downloaded or
//! linked at build time, and a machine without it falls back to the other engines.
//!
//! Invariants: one LiteRT environment per process (made on first use, never destroyed, like
//! ONNX Runtime's); every compiled model owns its tensor buffers, allocated once, so a run
//! copies the input in and the outputs out and allocates nothing (but for a few small vectors:
//! the handle lists, and in the single face mesh with attention its custom kernels').
//! Custom kernels (that model's three operations) report their errors to the run that called
//! them, since LiteRT discards the statuses they return.

mod kernels;

use super::GazeError;
use super::engine::{Engine, Model, ModelSet};
use kernels::{CUSTOM_OP_KERNEL, CustomKernel, CustomOpKernel, OpKind};
use std::ffi::{c_char, c_int, c_void};
use std::path::PathBuf;
use std::ptr::null_mut;
use std::sync::OnceLock;

type Status = c_int;
type Handle = *mut c_void;

/// `kLiteRtHwAcceleratorCpu` (litert_common.h).
const HW_ACCELERATOR_CPU: c_int = 1;
/// `kLiteRtTensorBufferLockModeRead` / `Write` (litert_common.h).
const LOCK_READ: c_int = 0;
const LOCK_WRITE: c_int = 1;
/// `kLiteRtElementTypeFloat32` (litert_model_types.h: the TFLite type code 1).
const ELEMENT_FLOAT32: c_int = 1;
/// The threads XNNPACK may use: one, as for the other engines (the game needs the other core).
const CPU_OPTIONS_TOML: &str = "num_threads = 1\n";
/// The opaque-options identifier of LiteRT's CPU (XNNPACK) options.
const CPU_OPTIONS_ID: &str = "xnnpack";

/// `kLiteRtEnvOptionTagMinLoggerSeverity` (litert_environment_options.h) and
/// `kLiteRtLogSeverityError`: LiteRT prints only errors (not its INFO lines about
/// accelerators it looked for).
const ENV_MIN_LOGGER_SEVERITY: c_int = 25;
const LOG_SEVERITY_ERROR: i64 = 3;
/// `kLiteRtAnyTypeInt` (litert_any.h).
const ANY_TYPE_INT: c_int = 2;

/// `LiteRtEnvOption` (litert_environment_options.h, 24 bytes, value at offset 8): a tag and a
/// `LiteRtAny`, here always an integer.
#[repr(C)]
struct EnvOption {
    tag: c_int,
    any_type: AnyInt,
}

/// `LiteRtAny` holding an `int64_t` (the union's other members are never used here).
#[repr(C)]
struct AnyInt {
    any_type: c_int,
    int_value: i64,
}

const _: () = assert!(std::mem::size_of::<EnvOption>() == 24);

/// `LiteRtLayout` (litert_layout.h): a 7-bit rank and a has-strides bit in one `unsigned int`,
/// then up to 8 dimensions and strides.
#[repr(C)]
#[derive(Clone, Copy)]
struct Layout {
    rank_and_flags: u32,
    dimensions: [i32; 8],
    strides: [u32; 8],
}

/// `LiteRtRankedTensorType` (litert_model_types.h, 72 bytes on 64-bit targets, asserted there).
#[repr(C)]
#[derive(Clone, Copy)]
struct RankedTensorType {
    element_type: c_int,
    layout: Layout,
}

const _: () = assert!(std::mem::size_of::<RankedTensorType>() == 72);

impl RankedTensorType {
    fn zeroed() -> Self {
        Self {
            element_type: 0,
            layout: Layout {
                rank_and_flags: 0,
                dimensions: [0; 8],
                strides: [0; 8],
            },
        }
    }

    /// Elements in the tensor, or `None` for a dynamic or bad shape.
    fn elements(&self) -> Option<usize> {
        let rank = (self.layout.rank_and_flags & 0x7f) as usize;
        if rank > 8 {
            return None;
        }
        self.layout.dimensions[..rank]
            .iter()
            .try_fold(1usize, |n, &d| usize::try_from(d).ok().map(|d| n * d))
    }
}

/// `LiteRtAddCustomOpKernelOption`.
type AddCustomOpKernel = unsafe extern "C" fn(
    Handle,
    *const c_char,
    c_int,
    *const CustomOpKernel,
    *mut c_void,
) -> Status;

/// The C API functions used, resolved once from the library.
struct Api {
    create_environment: unsafe extern "C" fn(c_int, *const c_void, *mut Handle) -> Status,
    create_model_from_buffer:
        unsafe extern "C" fn(Handle, *const c_void, usize, *mut Handle) -> Status,
    destroy_model: unsafe extern "C" fn(Handle),
    get_model_signature: unsafe extern "C" fn(Handle, usize, *mut Handle) -> Status,
    num_signature_inputs: unsafe extern "C" fn(Handle, *mut usize) -> Status,
    num_signature_outputs: unsafe extern "C" fn(Handle, *mut usize) -> Status,
    signature_input: unsafe extern "C" fn(Handle, usize, *mut Handle) -> Status,
    signature_output: unsafe extern "C" fn(Handle, usize, *mut Handle) -> Status,
    ranked_tensor_type: unsafe extern "C" fn(Handle, *mut RankedTensorType) -> Status,
    create_options: unsafe extern "C" fn(*mut Handle) -> Status,
    destroy_options: unsafe extern "C" fn(Handle),
    set_accelerators: unsafe extern "C" fn(Handle, c_int) -> Status,
    create_opaque_options: unsafe extern "C" fn(
        *const c_char,
        *mut c_void,
        Option<unsafe extern "C" fn(*mut c_void)>,
        *mut Handle,
    ) -> Status,
    add_opaque_options: unsafe extern "C" fn(Handle, Handle) -> Status,
    destroy_opaque_options: unsafe extern "C" fn(Handle),
    create_compiled_model: unsafe extern "C" fn(Handle, Handle, Handle, *mut Handle) -> Status,
    destroy_compiled_model: unsafe extern "C" fn(Handle),
    input_requirements: unsafe extern "C" fn(Handle, usize, usize, *mut Handle) -> Status,
    output_requirements: unsafe extern "C" fn(Handle, usize, usize, *mut Handle) -> Status,
    create_managed_buffer:
        unsafe extern "C" fn(Handle, *const RankedTensorType, Handle, *mut Handle) -> Status,
    destroy_buffer: unsafe extern "C" fn(Handle),
    lock_buffer: unsafe extern "C" fn(Handle, *mut *mut c_void, c_int) -> Status,
    unlock_buffer: unsafe extern "C" fn(Handle) -> Status,
    run_compiled_model:
        unsafe extern "C" fn(Handle, usize, usize, *mut Handle, usize, *mut Handle) -> Status,
    /// The three below are needed by the single face mesh with attention only, and are
    /// `None` in a library without them (the two models still run).
    add_custom_op_kernel: Option<AddCustomOpKernel>,
    buffer_tensor_type: Option<unsafe extern "C" fn(Handle, *mut RankedTensorType) -> Status>,
    tensor_name: Option<unsafe extern "C" fn(Handle, *mut *const c_char) -> Status>,
    /// Keeps the library mapped for as long as the pointers above are used (for ever).
    _library: libloading::Library,
}

/// A process-wide LiteRT: the library, its functions and its one environment.
struct Runtime {
    api: Api,
    env: Handle,
    path: PathBuf,
}

// SAFETY: the environment is created once and only read afterwards. LiteRT shares it between
// compiled models; each engine (and so each compiled model) is used by one thread at a time.
unsafe impl Send for Runtime {}
unsafe impl Sync for Runtime {}

static RUNTIME: OnceLock<Result<Runtime, String>> = OnceLock::new();

/// A status code's name (the library exports no `LiteRtGetStatusString`).
fn status_name(s: Status) -> String {
    let name = match s {
        1 => "invalid argument",
        2 => "memory allocation failure",
        3 => "runtime failure",
        4 => "missing input tensor",
        5 => "unsupported",
        6 => "not found",
        8 => "wrong version",
        500 => "file I/O",
        501 => "invalid flatbuffer",
        502 => "dynamic loading",
        504 => "compilation",
        1000 => "index out of bounds",
        _ => "error",
    };
    format!("{name} (LiteRT status {s})")
}

fn check(what: &str, s: Status) -> Result<(), String> {
    if s == 0 {
        Ok(())
    } else {
        Err(format!("{what}: {}", status_name(s)))
    }
}

/// Where LiteRT's shared library is looked for, in order: `LITERT_LIB_PATH`, then the
/// `ai-edge-litert` Python wheel (`pip install ai-edge-litert`) in the active virtual
/// environment, the user's site-packages and the system's.
pub fn find_litert() -> Option<PathBuf> {
    if let Some(p) = std::env::var_os("LITERT_LIB_PATH").filter(|p| !p.is_empty()) {
        return Some(PathBuf::from(p));
    }
    super::engine::find_in_site_packages("ai_edge_litert", "libLiteRt.so")
}

/// The oldest `ai-edge-litert` whose C API matches the one declared here: 2.1.6 added the
/// environment argument of `LiteRtCreateModelFromBuffer` and the TOML CPU options (an older
/// library would read our arguments wrongly and crash, not fail).
const MIN_WHEEL_VERSION: (u32, u32, u32) = (2, 1, 6);

/// Refuses a library from an `ai-edge-litert` wheel older than [`MIN_WHEEL_VERSION`] (or of
/// another major version), read from the `ai_edge_litert-X.Y.Z.dist-info` folder beside its
/// package. A library with no such folder (one pointed at with `LITERT_LIB_PATH`) is taken on
/// trust.
fn check_wheel_version(lib: &std::path::Path) -> Result<(), String> {
    let Some(site) = lib.parent().and_then(|p| p.parent()) else {
        return Ok(());
    };
    let Ok(entries) = std::fs::read_dir(site) else {
        return Ok(());
    };
    for e in entries.filter_map(|e| e.ok()) {
        let name = e.file_name().to_string_lossy().into_owned();
        let Some(version) = name
            .strip_prefix("ai_edge_litert-")
            .and_then(|v| v.strip_suffix(".dist-info"))
        else {
            continue;
        };
        let nums: Vec<u32> = version
            .split('.')
            .map(|p| {
                p.chars()
                    .take_while(char::is_ascii_digit)
                    .collect::<String>()
                    .parse()
                    .unwrap_or(0)
            })
            .collect();
        let v = (
            nums.first().copied().unwrap_or(0),
            nums.get(1).copied().unwrap_or(0),
            nums.get(2).copied().unwrap_or(0),
        );
        if v.0 != MIN_WHEEL_VERSION.0 || v < MIN_WHEEL_VERSION {
            let (a, b, c) = MIN_WHEEL_VERSION;
            return Err(format!(
                "ai-edge-litert {version} is not supported (2.x from {a}.{b}.{c}; \
                 `pip install ai-edge-litert==2.3.0`)"
            ));
        }
    }
    Ok(())
}

fn runtime() -> Result<&'static Runtime, String> {
    RUNTIME
        .get_or_init(|| {
            let path = find_litert().ok_or(
                "no LiteRT library found (set LITERT_LIB_PATH or `pip install ai-edge-litert`)"
                    .to_string(),
            )?;
            let at = |e: String| format!("{}: {e}", path.display());
            check_wheel_version(&path).map_err(at)?;
            // SAFETY: loading runs the library's initialisers; libLiteRt.so is a plain C API
            // library with no unusual load-time behaviour.
            let library =
                unsafe { libloading::Library::new(&path) }.map_err(|e| at(e.to_string()))?;
            // SAFETY: each symbol is declared with the signature of litert/c/*.h (LiteRT 2.x).
            let api = unsafe { load_api(library) }.map_err(at)?;
            let mut env: Handle = null_mut();
            let quiet = EnvOption {
                tag: ENV_MIN_LOGGER_SEVERITY,
                any_type: AnyInt {
                    any_type: ANY_TYPE_INT,
                    int_value: LOG_SEVERITY_ERROR,
                },
            };
            // SAFETY: one option, read during the call; `env` receives the new environment.
            check("creating the environment", unsafe {
                (api.create_environment)(1, (&raw const quiet).cast(), &mut env)
            })
            .map_err(at)?;
            Ok(Runtime { api, env, path })
        })
        .as_ref()
        .map_err(Clone::clone)
}

/// Resolves every function of [`Api`] from `library`.
///
/// # Safety
/// The library must export LiteRT 2.x's C API with the signatures declared in [`Api`].
unsafe fn load_api(library: libloading::Library) -> Result<Api, String> {
    macro_rules! sym {
        ($name:literal) => {
            // SAFETY: the caller guarantees the symbol has the field's function type.
            unsafe { symbol(&library, concat!($name, "\0")) }?
        };
    }
    Ok(Api {
        create_environment: sym!("LiteRtCreateEnvironment"),
        create_model_from_buffer: sym!("LiteRtCreateModelFromBuffer"),
        destroy_model: sym!("LiteRtDestroyModel"),
        get_model_signature: sym!("LiteRtGetModelSignature"),
        num_signature_inputs: sym!("LiteRtGetNumSignatureInputs"),
        num_signature_outputs: sym!("LiteRtGetNumSignatureOutputs"),
        signature_input: sym!("LiteRtGetSignatureInputTensorByIndex"),
        signature_output: sym!("LiteRtGetSignatureOutputTensorByIndex"),
        ranked_tensor_type: sym!("LiteRtGetRankedTensorType"),
        create_options: sym!("LiteRtCreateOptions"),
        destroy_options: sym!("LiteRtDestroyOptions"),
        set_accelerators: sym!("LiteRtSetOptionsHardwareAccelerators"),
        create_opaque_options: sym!("LiteRtCreateOpaqueOptions"),
        add_opaque_options: sym!("LiteRtAddOpaqueOptions"),
        destroy_opaque_options: sym!("LiteRtDestroyOpaqueOptions"),
        create_compiled_model: sym!("LiteRtCreateCompiledModel"),
        destroy_compiled_model: sym!("LiteRtDestroyCompiledModel"),
        input_requirements: sym!("LiteRtGetCompiledModelInputBufferRequirements"),
        output_requirements: sym!("LiteRtGetCompiledModelOutputBufferRequirements"),
        create_managed_buffer: sym!("LiteRtCreateManagedTensorBufferFromRequirements"),
        destroy_buffer: sym!("LiteRtDestroyTensorBuffer"),
        lock_buffer: sym!("LiteRtLockTensorBuffer"),
        unlock_buffer: sym!("LiteRtUnlockTensorBuffer"),
        run_compiled_model: sym!("LiteRtRunCompiledModel"),
        // SAFETY (three): as for `sym!`; a missing one is `None`.
        add_custom_op_kernel: unsafe { symbol(&library, "LiteRtAddCustomOpKernelOption\0") }.ok(),
        buffer_tensor_type: unsafe { symbol(&library, "LiteRtGetTensorBufferTensorType\0") }.ok(),
        tensor_name: unsafe { symbol(&library, "LiteRtGetTensorName\0") }.ok(),
        _library: library,
    })
}

/// The function `name` (NUL-terminated) of `library`, as the fn-pointer type `T`.
///
/// # Safety
/// `T` must be the symbol's true function type.
unsafe fn symbol<T: Copy>(library: &libloading::Library, name: &str) -> Result<T, String> {
    // SAFETY: forwarded to the caller.
    unsafe { library.get::<T>(name.as_bytes()) }
        .map(|s| *s)
        .map_err(|e| format!("{}: {e}", name.trim_end_matches('\0')))
}

/// Frees the CPU options' TOML text when LiteRT is done with it.
unsafe extern "C" fn free_cstring(p: *mut c_void) {
    if !p.is_null() {
        // SAFETY: `p` came from `CString::into_raw` in `compile`.
        drop(unsafe { std::ffi::CString::from_raw(p.cast()) });
    }
}

/// A model's flatbuffer, 64-byte aligned (include_bytes! gives no alignment) and kept alive
/// as long as the LiteRT model that reads it.
struct AlignedBytes {
    blocks: Vec<Block>,
    len: usize,
}

#[repr(C, align(64))]
#[derive(Clone, Copy)]
struct Block([u8; 64]);

impl AlignedBytes {
    fn new(bytes: &[u8]) -> Self {
        let mut blocks = vec![Block([0; 64]); bytes.len().div_ceil(64)];
        for (block, chunk) in blocks.iter_mut().zip(bytes.chunks(64)) {
            block.0[..chunk.len()].copy_from_slice(chunk);
        }
        Self {
            blocks,
            len: bytes.len(),
        }
    }

    fn as_ptr(&self) -> *const c_void {
        self.blocks.as_ptr().cast()
    }
}

/// One tensor buffer of a compiled model, its element count and its tensor's name.
struct Buffer {
    handle: Handle,
    elements: usize,
    name: String,
}

/// One compiled model with its buffers. Dropping it frees them in reverse order.
struct Compiled {
    rt: &'static Runtime,
    model: Handle,
    compiled: Handle,
    inputs: Vec<Buffer>,
    /// In the model's order.
    outputs: Vec<Buffer>,
    /// `order[k]` = the index in `outputs` of the k-th output the pipeline expects (the ONNX
    /// files' order, matched by element count; or by name, see [`Outputs`]).
    order: Vec<usize>,
    /// The custom kernels the model calls, alive until after the compiled model (fields drop
    /// after `Drop::drop`); boxed, since LiteRT holds their addresses.
    #[allow(clippy::vec_box)]
    kernels: Vec<Box<CustomKernel>>,
    _bytes: AlignedBytes,
}

/// How a compiled model's outputs are put in the pipeline's order.
enum Outputs {
    /// One output of each element count, in this order.
    BySize(&'static [usize]),
    /// The outputs of these names (or, for an empty name, of this element count), in order.
    ByName(&'static [(&'static str, usize)]),
}

/// What [`Compiled::new`] compiles.
struct Spec {
    /// The file, for messages.
    name: &'static str,
    /// Input side, px (one `side × side × 3` input).
    side: usize,
    outputs: Outputs,
    /// Registers MediaPipe's three custom operations ([`super::attention`]).
    custom_ops: bool,
}

impl Spec {
    fn of(model: Model) -> Self {
        Self {
            name: model.tflite_name(),
            side: model.input_size(),
            outputs: Outputs::BySize(model.output_lens()),
            custom_ops: false,
        }
    }
}

impl Drop for Compiled {
    fn drop(&mut self) {
        let api = &self.rt.api;
        // SAFETY: each handle was created by LiteRT, is destroyed once, buffers before the
        // compiled model before the model.
        unsafe {
            for b in self.inputs.iter().chain(&self.outputs) {
                (api.destroy_buffer)(b.handle);
            }
            if !self.compiled.is_null() {
                (api.destroy_compiled_model)(self.compiled);
            }
            if !self.model.is_null() {
                (api.destroy_model)(self.model);
            }
        }
    }
}

impl Compiled {
    /// Loads and compiles `bytes` for the CPU (XNNPACK, one thread) and allocates its buffers.
    fn new(rt: &'static Runtime, spec: Spec, bytes: &[u8]) -> Result<Self, String> {
        let api = &rt.api;
        let bytes = AlignedBytes::new(bytes);
        let mut this = Compiled {
            rt,
            model: null_mut(),
            compiled: null_mut(),
            inputs: Vec::new(),
            outputs: Vec::new(),
            order: Vec::new(),
            kernels: Vec::new(),
            _bytes: bytes,
        };
        // SAFETY (whole block): every call follows litert/c/*.h; out-pointers point at live
        // locals; handles are stored in `this` at once so that Drop frees them on any error.
        unsafe {
            check(
                "reading the model",
                (api.create_model_from_buffer)(
                    rt.env,
                    this._bytes.as_ptr(),
                    this._bytes.len,
                    &mut this.model,
                ),
            )?;
            let mut options: Handle = null_mut();
            check("creating options", (api.create_options)(&mut options))?;
            let compiled = (|| {
                check(
                    "choosing the CPU",
                    (api.set_accelerators)(options, HW_ACCELERATOR_CPU),
                )?;
                let toml = std::ffi::CString::new(CPU_OPTIONS_TOML).expect("no NUL");
                let id = std::ffi::CString::new(CPU_OPTIONS_ID).expect("no NUL");
                let payload = toml.into_raw();
                let mut opaque: Handle = null_mut();
                let s = (api.create_opaque_options)(
                    id.as_ptr(),
                    payload.cast(),
                    Some(free_cstring),
                    &mut opaque,
                );
                if s != 0 {
                    free_cstring(payload.cast());
                    return Err(format!("CPU options: {}", status_name(s)));
                }
                let s = (api.add_opaque_options)(options, opaque);
                if s != 0 {
                    // Not taken by the options: ours to free (its destructor frees the text).
                    (api.destroy_opaque_options)(opaque);
                    return Err(format!("adding the CPU options: {}", status_name(s)));
                }
                if spec.custom_ops {
                    let (Some(add), Some(_)) = (api.add_custom_op_kernel, api.buffer_tensor_type)
                    else {
                        return Err("this LiteRT has no custom-kernel API (2.3 has)".into());
                    };
                    for kind in [OpKind::Matrix, OpKind::Tensor, OpKind::Landmarks] {
                        this.kernels.push(Box::new(CustomKernel::new(kind, rt)));
                        let kernel: &CustomKernel = this.kernels.last().expect("just pushed");
                        let name = std::ffi::CString::new(kind.name()).expect("no NUL");
                        let user = std::ptr::from_ref(kernel).cast_mut().cast();
                        let s = add(options, name.as_ptr(), 1, &CUSTOM_OP_KERNEL, user);
                        if s != 0 {
                            return Err(format!("adding {}: {}", kind.name(), status_name(s)));
                        }
                    }
                }
                let mut compiled: Handle = null_mut();
                check(
                    "compiling the model",
                    (api.create_compiled_model)(rt.env, this.model, options, &mut compiled),
                )?;
                Ok(compiled)
            })();
            (api.destroy_options)(options);
            this.compiled = compiled?;
            for k in &this.kernels {
                k.check_compiled()?;
            }

            let mut signature: Handle = null_mut();
            check(
                "reading the signature",
                (api.get_model_signature)(this.model, 0, &mut signature),
            )?;
            let (mut n_in, mut n_out) = (0usize, 0usize);
            check(
                "counting inputs",
                (api.num_signature_inputs)(signature, &mut n_in),
            )?;
            check(
                "counting outputs",
                (api.num_signature_outputs)(signature, &mut n_out),
            )?;
            for (count, is_input) in [(n_in, true), (n_out, false)] {
                for i in 0..count {
                    let mut tensor: Handle = null_mut();
                    let getter = if is_input {
                        api.signature_input
                    } else {
                        api.signature_output
                    };
                    check("reading a tensor", getter(signature, i, &mut tensor))?;
                    let mut name: *const c_char = std::ptr::null();
                    let named = api.tensor_name.is_some_and(|f| f(tensor, &mut name) == 0);
                    let name = if named && !name.is_null() {
                        std::ffi::CStr::from_ptr(name)
                            .to_string_lossy()
                            .into_owned()
                    } else {
                        String::new()
                    };
                    let mut ty = RankedTensorType::zeroed();
                    check(
                        "reading a tensor type",
                        (api.ranked_tensor_type)(tensor, &mut ty),
                    )?;
                    if ty.element_type != ELEMENT_FLOAT32 {
                        return Err(format!(
                            "tensor {i} is not float32 (type {})",
                            ty.element_type
                        ));
                    }
                    let elements = ty.elements().ok_or("a tensor with a dynamic shape")?;
                    let mut req: Handle = null_mut();
                    let requirements = if is_input {
                        api.input_requirements
                    } else {
                        api.output_requirements
                    };
                    check(
                        "reading buffer requirements",
                        requirements(this.compiled, 0, i, &mut req),
                    )?;
                    let mut handle: Handle = null_mut();
                    check(
                        "allocating a buffer",
                        (api.create_managed_buffer)(rt.env, &ty, req, &mut handle),
                    )?;
                    let list = if is_input {
                        &mut this.inputs
                    } else {
                        &mut this.outputs
                    };
                    list.push(Buffer {
                        handle,
                        elements,
                        name,
                    });
                }
            }
        }
        let side = spec.side;
        match this.inputs.as_slice() {
            [b] if b.elements == side * side * 3 => {}
            _ => {
                return Err(format!(
                    "expected one {side}×{side}×3 input, got {:?}",
                    this.inputs.iter().map(|b| b.elements).collect::<Vec<_>>()
                ));
            }
        }
        let found: Vec<(&str, usize)> = this
            .outputs
            .iter()
            .map(|b| (b.name.as_str(), b.elements))
            .collect();
        let wanted: Vec<(&str, usize)> = match spec.outputs {
            Outputs::BySize(sizes) => sizes.iter().map(|&n| ("", n)).collect(),
            Outputs::ByName(names) => names.to_vec(),
        };
        for &(name, len) in &wanted {
            let fits = |i: usize| {
                found[i].1 == len
                    && (name.is_empty() || found[i].0 == name)
                    && !this.order.contains(&i)
            };
            match (0..found.len()).find(|&i| fits(i)) {
                Some(i) => this.order.push(i),
                None => {
                    return Err(format!(
                        "{}: outputs {found:?}; expected {wanted:?}",
                        spec.name
                    ));
                }
            }
        }
        Ok(this)
    }

    fn run(&mut self, input: &[f32], outputs: &mut Vec<Vec<f32>>) -> Result<(), String> {
        let api = &self.rt.api;
        let inp = &self.inputs[0];
        if input.len() != inp.elements {
            return Err(format!(
                "input of {} values, expected {}",
                input.len(),
                inp.elements
            ));
        }
        // SAFETY: a locked managed buffer is host memory of at least `elements` f32s (its
        // type was checked float32 with that shape); it is unlocked before the run.
        unsafe {
            let mut addr: *mut c_void = null_mut();
            check(
                "locking the input",
                (api.lock_buffer)(inp.handle, &mut addr, LOCK_WRITE),
            )?;
            std::ptr::copy_nonoverlapping(input.as_ptr(), addr.cast::<f32>(), input.len());
            check("unlocking the input", (api.unlock_buffer)(inp.handle))?;
            for k in &self.kernels {
                k.start_run();
            }
            let mut ins: Vec<Handle> = self.inputs.iter().map(|b| b.handle).collect();
            let mut outs: Vec<Handle> = self.outputs.iter().map(|b| b.handle).collect();
            let ran = check(
                "running",
                (api.run_compiled_model)(
                    self.compiled,
                    0,
                    ins.len(),
                    ins.as_mut_ptr(),
                    outs.len(),
                    outs.as_mut_ptr(),
                ),
            );
            // LiteRT ignores what a custom kernel returns: each says here whether it ran every
            // node, and well.
            for k in &self.kernels {
                k.check_run()?;
            }
            ran?;
            outputs.resize(self.order.len(), Vec::new());
            for (slot, &i) in outputs.iter_mut().zip(&self.order) {
                let b = &self.outputs[i];
                check(
                    "locking an output",
                    (api.lock_buffer)(b.handle, &mut addr, LOCK_READ),
                )?;
                slot.clear();
                slot.extend_from_slice(std::slice::from_raw_parts(addr.cast::<f32>(), b.elements));
                check("unlocking an output", (api.unlock_buffer)(b.handle))?;
            }
        }
        Ok(())
    }
}

/// LiteRT compiled models, one per model, on the CPU with XNNPACK and one thread.
pub struct LiteRtEngine {
    models: Vec<Compiled>,
    /// MediaPipe's single face mesh with attention, when offered
    /// ([`LiteRtEngine::with_one_model`]).
    attention: Option<Compiled>,
    library: PathBuf,
}

/// The face mesh with attention's outputs in [`Engine::run_face_with_irises`]'s order: the
/// mesh, the face flag, the subject's right eye and its iris (MediaPipe's "left" ones: its
/// names follow the image, not the subject; point 0 of this contour is mesh point 33).
const ATTENTION_OUTPUTS: &[(&str, usize)] = &[
    ("output_mesh_identity", 1404),
    ("conv_faceflag", 1),
    ("output_left_eye", 142),
    ("output_left_iris", 10),
];

// SAFETY: a compiled model and its buffers are used by one thread at a time (the engine is
// `&mut` to run); LiteRT keeps no thread-local state tied to them.
unsafe impl Send for LiteRtEngine {}

impl LiteRtEngine {
    /// Loads LiteRT (see [`find_litert`]) and compiles the models' `.tflite` files.
    pub fn new(models: &ModelSet) -> Result<Self, GazeError> {
        let rt = runtime().map_err(GazeError::Engine)?;
        let mut compiled = Vec::new();
        for m in Model::ALL {
            let c = Compiled::new(rt, Spec::of(m), models.tflite(m)).map_err(|message| {
                GazeError::Model {
                    model: m.tflite_name(),
                    message,
                }
            })?;
            compiled.push(c);
        }
        Ok(Self {
            models: compiled,
            attention: None,
            library: rt.path.clone(),
        })
    }
}

impl LiteRtEngine {
    /// Offers MediaPipe's single face mesh with attention to the tracker
    /// ([`Engine::run_face_with_irises`]): the mesh and the eyes in one pass, 0.5–0.7× the
    /// tracked frame of the two models. Compiled here, so that a failure shows at start-up.
    /// Its landmarks are its own, not the two models' (README, "The single model"), and the
    /// classifier has a fit of its own for them; `auto` and `--engine litert-one` use it.
    pub fn with_one_model(mut self) -> Result<Self, GazeError> {
        self.add_one_model()?;
        Ok(self)
    }

    /// [`LiteRtEngine::with_one_model`] in place: on an error the engine is left as it was,
    /// running the face mesh and iris models.
    pub fn add_one_model(&mut self) -> Result<(), GazeError> {
        use super::attention::{FILE_NAME, MODEL, custom_ops_at_version_1};
        let compiled = (|| {
            let rt = runtime()?;
            let bytes = custom_ops_at_version_1(MODEL)?;
            let spec = Spec {
                name: FILE_NAME,
                side: 192,
                outputs: Outputs::ByName(ATTENTION_OUTPUTS),
                custom_ops: true,
            };
            Compiled::new(rt, spec, &bytes)
        })()
        .map_err(|message| GazeError::Model {
            model: FILE_NAME,
            message,
        })?;
        self.attention = Some(compiled);
        Ok(())
    }
}

impl Engine for LiteRtEngine {
    fn describe(&self) -> String {
        let one = if self.attention.is_some() {
            ", one model: the face mesh with attention"
        } else {
            ""
        };
        format!("litert (LiteRT + XNNPACK{one}, {})", self.library.display())
    }

    fn run(
        &mut self,
        model: Model,
        input: &[f32],
        outputs: &mut Vec<Vec<f32>>,
    ) -> Result<(), GazeError> {
        self.models[model as usize]
            .run(input, outputs)
            .map_err(|message| GazeError::Model {
                model: model.tflite_name(),
                message,
            })
    }

    fn offers_face_with_irises(&self) -> bool {
        self.attention.is_some()
    }

    fn run_face_with_irises(
        &mut self,
        input: &[f32],
        outputs: &mut Vec<Vec<f32>>,
    ) -> Option<Result<(), GazeError>> {
        let compiled = self.attention.as_mut()?;
        Some(
            compiled
                .run(input, outputs)
                .map_err(|message| GazeError::Model {
                    model: super::attention::FILE_NAME,
                    message,
                }),
        )
    }
}
