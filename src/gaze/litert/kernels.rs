//! LiteRT custom kernels for MediaPipe's face mesh with attention: its three custom
//! operations ([`crate::gaze::attention`]) behind `LiteRtCustomOpKernel`'s four C callbacks.
//!
//! Invariants: a [`CustomKernel`] outlives the compiled model that calls it (its parent holds
//! it boxed, dropped after the model); a callback never unwinds into C (a panic becomes an
//! error) and never loses an error (LiteRT discards the statuses: the kernel keeps the first,
//! and the run that called it reports it).

use super::*;

/// `LiteRtCustomOpKernel` (litert_custom_op_kernel.h): the four callbacks of a custom
/// operation, each given the `user_data` it was registered with.
#[repr(C)]
pub(super) struct CustomOpKernel {
    init: unsafe extern "C" fn(*mut c_void, *const c_void, usize) -> Status,
    get_output_layouts:
        unsafe extern "C" fn(*mut c_void, usize, *const Layout, usize, *mut Layout) -> Status,
    run: unsafe extern "C" fn(*mut c_void, usize, *const Handle, usize, *mut Handle) -> Status,
    destroy: unsafe extern "C" fn(*mut c_void) -> Status,
}

/// The callbacks of every [`CustomKernel`] (which one is the `user_data`).
pub(super) static CUSTOM_OP_KERNEL: CustomOpKernel = CustomOpKernel {
    init: kernel_init,
    get_output_layouts: kernel_output_layouts,
    run: kernel_run,
    destroy: kernel_destroy,
};

/// `kLiteRtStatusErrorInvalidArgument` / `kLiteRtStatusErrorRuntimeFailure` (litert_common.h).
const STATUS_INVALID_ARGUMENT: Status = 1;
const STATUS_RUNTIME_FAILURE: Status = 3;

/// Which of MediaPipe's custom operations a kernel runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum OpKind {
    Matrix,
    Tensor,
    Landmarks,
}

impl OpKind {
    pub(super) fn name(self) -> &'static str {
        use crate::gaze::attention::*;
        match self {
            OpKind::Matrix => LANDMARKS_TO_MATRIX,
            OpKind::Tensor => TRANSFORM_TENSOR,
            OpKind::Landmarks => TRANSFORM_LANDMARKS,
        }
    }
}

/// One custom operation's kernel for every node of it in a model.
///
/// LiteRT gives a kernel one `user_data` for all its nodes: `Init` sees each node's options
/// once, in node order, and `Run` does not say which node runs. The nodes run in node order
/// on every invocation (the interpreter's plan; custom nodes are never delegated), so the
/// k-th `Run` of an invocation is the k-th node: [`CustomKernel::start_run`] rewinds the
/// count before each. Only `Landmarks2TransformMatrix` nodes differ in their options.
pub(super) struct CustomKernel {
    kind: OpKind,
    rt: &'static Runtime,
    nodes: std::sync::Mutex<Vec<NodeOptions>>,
    next: std::sync::atomic::AtomicUsize,
    /// The first error of a callback since the last check (LiteRT discards their statuses).
    error: std::sync::Mutex<Option<String>>,
}

#[derive(Debug, Clone)]
enum NodeOptions {
    Matrix(std::sync::Arc<crate::gaze::attention::MatrixOptions>),
    /// Crop width, height.
    Tensor((usize, usize)),
    Landmarks,
}

impl CustomKernel {
    pub(super) fn new(kind: OpKind, rt: &'static Runtime) -> Self {
        Self {
            kind,
            rt,
            nodes: std::sync::Mutex::new(Vec::new()),
            next: std::sync::atomic::AtomicUsize::new(0),
            error: std::sync::Mutex::new(None),
        }
    }

    /// Records a callback's error (the first since the last check).
    fn fail(&self, e: String) {
        if let Ok(mut slot) = self.error.lock() {
            slot.get_or_insert(format!("{}: {e}", self.kind.name()));
        }
    }

    fn take_error(&self) -> Option<String> {
        self.error.lock().ok().and_then(|mut e| e.take())
    }

    /// After compiling: every node's options read, and some node of this kind present.
    pub(super) fn check_compiled(&self) -> Result<(), String> {
        if let Some(e) = self.take_error() {
            return Err(e);
        }
        let n = self.nodes.lock().map_err(|_| "poisoned")?.len();
        if n == 0 {
            return Err(format!("no {} node in the model", self.kind.name()));
        }
        Ok(())
    }

    /// After a run: no error, and each node ran once (so the k-th call was the k-th node).
    pub(super) fn check_run(&self) -> Result<(), String> {
        if let Some(e) = self.take_error() {
            return Err(e);
        }
        let ran = self.next.load(std::sync::atomic::Ordering::Relaxed);
        let n = self.nodes.lock().map_err(|_| "poisoned")?.len();
        if ran != n {
            return Err(format!(
                "{}: {ran} calls for {n} nodes in one run",
                self.kind.name()
            ));
        }
        Ok(())
    }

    pub(super) fn start_run(&self) {
        self.next.store(0, std::sync::atomic::Ordering::Relaxed);
    }

    fn init(&self, options: &[u8]) -> Result<(), String> {
        use crate::gaze::attention::{MatrixOptions, crop_size};
        let node = match self.kind {
            OpKind::Matrix => {
                NodeOptions::Matrix(std::sync::Arc::new(MatrixOptions::parse(options)?))
            }
            OpKind::Tensor => NodeOptions::Tensor(crop_size(options)?),
            OpKind::Landmarks => NodeOptions::Landmarks,
        };
        let mut nodes = self.nodes.lock().map_err(|_| "poisoned")?;
        // The output shape is given per kind, not per node: every crop must have one size.
        if let (NodeOptions::Tensor(size), Some(NodeOptions::Tensor(first))) =
            (&node, nodes.first())
            && size != first
        {
            return Err(format!("crops of {first:?} and {size:?} cells"));
        }
        nodes.push(node);
        Ok(())
    }

    /// The options of the node that runs now.
    fn this_node(&self) -> Result<NodeOptions, String> {
        let nodes = self.nodes.lock().map_err(|_| "poisoned")?;
        let k = self.next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        match nodes.len() {
            0 => Err(format!("{}: no node initialised", self.kind.name())),
            n => Ok(nodes[k % n].clone()),
        }
    }

    fn output_layout(&self, inputs: &[Layout]) -> Result<Layout, String> {
        let first = inputs.first().ok_or("no input")?;
        let mut out = Layout {
            rank_and_flags: 0,
            dimensions: [0; 8],
            strides: [0; 8],
        };
        match self.kind {
            OpKind::Matrix => {
                out.rank_and_flags = 3;
                out.dimensions[..3].copy_from_slice(&[1, 4, 4]);
            }
            OpKind::Tensor => {
                let nodes = self.nodes.lock().map_err(|_| "poisoned")?;
                let Some(NodeOptions::Tensor((w, h))) = nodes.first() else {
                    return Err("no crop size".into());
                };
                if first.rank_and_flags & 0x7f != 4 {
                    return Err("a feature map that is not NHWC".into());
                }
                let channels = first.dimensions[3];
                out.rank_and_flags = 4;
                out.dimensions[..4].copy_from_slice(&[1, *h as i32, *w as i32, channels]);
            }
            OpKind::Landmarks => out = *first,
        }
        Ok(out)
    }

    /// Runs one node: `inputs` and `outputs` are LiteRT tensor buffers.
    ///
    /// # Safety
    /// The handles must be live tensor buffers of host memory holding float32 tensors, none
    /// of the outputs also an input.
    unsafe fn run(&self, inputs: &[Handle], outputs: &[Handle]) -> Result<(), String> {
        use crate::gaze::attention::*;
        let node = self.this_node()?;
        let (Some(&out), Some(&first)) = (outputs.first(), inputs.first()) else {
            return Err("no input or output".into());
        };
        let api = &self.rt.api;
        // SAFETY (block): the caller guarantees live, distinct buffers; each is read or written
        // only while its `Locked` guard holds it, within the length of its own tensor type.
        unsafe {
            let src = Locked::new(api, first, LOCK_READ)?;
            let second = inputs
                .get(1)
                .map(|&b| Locked::new(api, b, LOCK_READ))
                .transpose()?;
            let mut dst = Locked::new(api, out, LOCK_WRITE)?;
            let matrix = || -> Result<Matrix, String> {
                second
                    .as_ref()
                    .and_then(|m| m.values().get(..16))
                    .and_then(|m| m.try_into().ok())
                    .ok_or("no 4 × 4 transform input".to_string())
            };
            let dims = &src.dims[..src.rank];
            let dst = dst.values_mut();
            match &node {
                NodeOptions::Matrix(o) => {
                    if dims.last() != Some(&3) {
                        return Err(format!("landmarks of shape {dims:?}, not (x, y, z) each"));
                    }
                    let m = landmarks_to_matrix(o, src.values())?;
                    let out = dst.get_mut(..16).ok_or("an output smaller than 4 × 4")?;
                    out.copy_from_slice(&m);
                    Ok(())
                }
                NodeOptions::Tensor(size) => match dims {
                    [1, h, w, c] => {
                        transform_tensor(src.values(), (*h, *w, *c), &matrix()?, *size, dst)
                    }
                    _ => Err(format!("a feature map of shape {dims:?}")),
                },
                NodeOptions::Landmarks => {
                    let point = dims.last().copied().unwrap_or(0);
                    transform_landmarks(src.values(), point, &matrix()?, dst)
                }
            }
        }
    }
}

/// A tensor buffer locked for host access, unlocked when dropped, with its shape and length
/// (float32 elements) from its tensor type.
struct Locked<'a> {
    api: &'a Api,
    handle: Handle,
    addr: *mut f32,
    len: usize,
    /// The tensor's dimensions (its rank of them).
    dims: [usize; 8],
    rank: usize,
}

impl<'a> Locked<'a> {
    /// # Safety
    /// `handle` must be a live tensor buffer of host memory holding a float32 tensor.
    unsafe fn new(api: &'a Api, handle: Handle, mode: c_int) -> Result<Self, String> {
        let mut ty = RankedTensorType::zeroed();
        let tensor_type = api.buffer_tensor_type.ok_or("no tensor-type API")?;
        // SAFETY: a live buffer (the caller's promise); `ty` is written by the call.
        check("a tensor type", unsafe { tensor_type(handle, &mut ty) })?;
        if ty.element_type != ELEMENT_FLOAT32 {
            return Err(format!("a tensor of type {}, not float32", ty.element_type));
        }
        let rank = ((ty.layout.rank_and_flags & 0x7f) as usize).min(8);
        let dims = ty.layout.dimensions.map(|d| d.max(0) as usize);
        let len = ty.elements().ok_or("a dynamic shape")?;
        let mut addr: *mut c_void = null_mut();
        // SAFETY: as above; `addr` receives the host address.
        check("locking a buffer", unsafe {
            (api.lock_buffer)(handle, &mut addr, mode)
        })?;
        let this = Self {
            api,
            handle,
            addr: addr.cast(),
            len,
            dims,
            rank,
        };
        if this.addr.is_null() && len > 0 {
            return Err("a buffer with no host memory".into());
        }
        Ok(this)
    }

    fn values(&self) -> &[f32] {
        if self.len == 0 {
            return &[];
        }
        // SAFETY: locked host memory of `len` float32s (its tensor type), alive while locked.
        unsafe { std::slice::from_raw_parts(self.addr, self.len) }
    }

    fn values_mut(&mut self) -> &mut [f32] {
        if self.len == 0 {
            return &mut [];
        }
        // SAFETY: as in `values`, locked for writing, and no other slice of it is alive.
        unsafe { std::slice::from_raw_parts_mut(self.addr, self.len) }
    }
}

impl Drop for Locked<'_> {
    fn drop(&mut self) {
        // SAFETY: the buffer was locked by `new` and is unlocked once.
        unsafe {
            (self.api.unlock_buffer)(self.handle);
        }
    }
}

/// Runs a callback's body, turning a panic into an error (a panic must not cross into C) and
/// recording any error on the kernel, since LiteRT discards the status returned.
///
/// # Safety
/// `user` must be the `CustomKernel` registered with these callbacks (alive as long as the
/// compiled model that calls them).
unsafe fn guarded(
    user: *mut c_void,
    body: impl FnOnce(&CustomKernel) -> Result<(), String>,
) -> Status {
    if user.is_null() {
        return STATUS_INVALID_ARGUMENT;
    }
    // SAFETY: the caller's promise.
    let kernel = unsafe { &*user.cast::<CustomKernel>() };
    let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| body(kernel)))
        .unwrap_or_else(|_| Err("panicked".into()));
    match result {
        Ok(()) => 0,
        Err(e) => {
            kernel.fail(e);
            STATUS_RUNTIME_FAILURE
        }
    }
}

/// `Init`: records a node's options (see [`CustomKernel`]).
unsafe extern "C" fn kernel_init(user: *mut c_void, data: *const c_void, len: usize) -> Status {
    // SAFETY: `user` is a registered kernel; `data` holds `len` bytes of the node's options,
    // read during the call only.
    unsafe {
        guarded(user, |kernel| {
            let options = if data.is_null() {
                &[][..]
            } else {
                std::slice::from_raw_parts(data.cast::<u8>(), len)
            };
            kernel.init(options)
        })
    }
}

/// `GetOutputLayouts`: the one output's shape.
unsafe extern "C" fn kernel_output_layouts(
    user: *mut c_void,
    n_in: usize,
    inputs: *const Layout,
    n_out: usize,
    outputs: *mut Layout,
) -> Status {
    // SAFETY: `user` is a registered kernel; LiteRT passes `n_in` input and `n_out` output
    // layouts, the one output written once its shape is known.
    unsafe {
        guarded(user, |kernel| {
            if n_out != 1 || inputs.is_null() || outputs.is_null() {
                return Err(format!("{n_out} outputs"));
            }
            let layout = kernel.output_layout(std::slice::from_raw_parts(inputs, n_in))?;
            *outputs = layout;
            Ok(())
        })
    }
}

/// `Run`: one node (see [`CustomKernel::run`]).
unsafe extern "C" fn kernel_run(
    user: *mut c_void,
    n_in: usize,
    inputs: *const Handle,
    n_out: usize,
    outputs: *mut Handle,
) -> Status {
    // SAFETY: `user` is a registered kernel; LiteRT passes `n_in` input and `n_out` output
    // buffers, live host-memory tensors for the duration of the call, the outputs distinct
    // from the inputs.
    unsafe {
        guarded(user, |kernel| {
            if inputs.is_null() || outputs.is_null() {
                return Err("no buffers".into());
            }
            let ins = std::slice::from_raw_parts(inputs, n_in);
            let outs = std::slice::from_raw_parts(outputs.cast_const(), n_out);
            kernel.run(ins, outs)
        })
    }
}

/// `Destroy`: nothing (the kernel is freed with its compiled model).
unsafe extern "C" fn kernel_destroy(_user: *mut c_void) -> Status {
    0
}
