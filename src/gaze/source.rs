//! Where frames come from: a webcam (nokhwa, on its own thread, frames stamped at capture)
//! or files (one image, or a folder of images played at a fixed rate, once or looping), and
//! recorded sample streams (features only). Every frame carries its capture stamp: the time on
//! its source's own clock (what the filter times actions by) and the wall instant (what
//! latency is measured from).

use super::GazeError;
use super::crop::RgbFrame;
use std::path::{Path, PathBuf};
use std::sync::mpsc;
use std::time::{Duration, Instant};

/// A frame and its capture stamp.
#[derive(Debug, Clone)]
pub struct TimedFrame {
    /// The image.
    pub frame: RgbFrame,
    /// Capture time on the source's own clock, s: 0 at its first frame or at its opening, and
    /// never going back for the source's whole life (a looping file source keeps counting).
    pub t_s: f64,
    /// The wall instant of capture (a camera's frame arriving, before it is decoded; a file's
    /// image once read): what capture → command latency is measured from.
    pub captured: Instant,
}

/// Frames, one at a time. `None` ends the stream.
pub trait FrameSource: Send {
    /// What this source is, for messages.
    fn describe(&self) -> String;
    /// The next frame (waiting for a camera), an error, or `None` at the end.
    fn next_frame(&mut self) -> Option<Result<TimedFrame, GazeError>>;
    /// What the person in front of the camera is being asked to do now (the calibration's
    /// prompt). A real camera ignores it; the virtual pilot does as it is told.
    fn prompt(&mut self, _action: crate::control::GazeAction) {}
}

/// Reads an image file as RGB.
pub fn load_image(path: &Path) -> Result<RgbFrame, GazeError> {
    let img = image::open(path).map_err(|e| GazeError::Image {
        path: path.to_owned(),
        message: e.to_string(),
    })?;
    Ok(RgbFrame::from_image(&img.to_rgb8()))
}

/// Images from files, stamped at a fixed frame rate: one file, or every PNG/JPEG in a folder
/// (sorted by name). Frame `k` is stamped `k / fps` s; a looping source starts again at the
/// first file when the last is played, and its stamps keep counting.
pub struct FileSource {
    files: Vec<PathBuf>,
    next: usize,
    fps: f64,
    repeat: usize,
    looping: bool,
    label: String,
}

impl FileSource {
    /// The image or folder at `path`, played at `fps`, each file `repeat` times (to make a
    /// still image a stream).
    pub fn open(path: &Path, fps: f64, repeat: usize) -> Result<Self, GazeError> {
        let io = |source| GazeError::Io {
            path: path.to_owned(),
            source,
        };
        let files = if path.is_dir() {
            let mut v: Vec<PathBuf> = std::fs::read_dir(path)
                .map_err(io)?
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| {
                    p.extension().and_then(|x| x.to_str()).is_some_and(|x| {
                        matches!(x.to_ascii_lowercase().as_str(), "png" | "jpg" | "jpeg")
                    })
                })
                .collect();
            v.sort();
            v
        } else {
            std::fs::metadata(path).map_err(io)?;
            vec![path.to_owned()]
        };
        if files.is_empty() {
            return Err(GazeError::Image {
                path: path.to_owned(),
                message: "no PNG or JPEG images here".into(),
            });
        }
        Ok(Self {
            label: format!(
                "{} ({} image{})",
                path.display(),
                files.len(),
                if files.len() == 1 { "" } else { "s" }
            ),
            files,
            next: 0,
            fps: fps.max(1e-3),
            repeat: repeat.max(1),
            looping: false,
        })
    }

    /// Plays the files again and again (`true`) instead of ending after the last one.
    pub fn looping(mut self, on: bool) -> Self {
        self.looping = on;
        self
    }

    /// The frame rate the files are stamped at, frames/s.
    pub fn fps(&self) -> f64 {
        self.fps
    }
}

impl FrameSource for FileSource {
    fn describe(&self) -> String {
        self.label.clone()
    }

    fn next_frame(&mut self) -> Option<Result<TimedFrame, GazeError>> {
        let k = self.next;
        let mut i = k / self.repeat;
        if self.looping {
            i %= self.files.len();
        }
        let file = self.files.get(i)?;
        self.next += 1;
        // A file's frame is "captured" once it is read into memory.
        Some(load_image(file).map(|frame| TimedFrame {
            frame,
            t_s: k as f64 / self.fps,
            captured: Instant::now(),
        }))
    }
}

/// Camera settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CameraRequest {
    /// Device index (`gazerace gaze --list-cameras` shows them).
    pub index: u32,
    /// Wanted resolution, px (the closest the camera offers is used).
    pub width: u32,
    /// Wanted height, px.
    pub height: u32,
    /// Wanted frames per second.
    pub fps: u32,
}

impl Default for CameraRequest {
    fn default() -> Self {
        Self {
            index: 0,
            width: 640,
            height: 480,
            fps: 30,
        }
    }
}

/// The cameras the system reports, as (index, name).
pub fn list_cameras() -> Result<Vec<(u32, String)>, GazeError> {
    let cams = nokhwa::query(nokhwa::utils::ApiBackend::Auto)
        .map_err(|e| GazeError::Camera(e.to_string()))?;
    Ok(cams
        .into_iter()
        .enumerate()
        .map(|(i, c)| {
            let idx = c.index().as_index().unwrap_or(i as u32);
            (idx, c.human_name())
        })
        .collect())
}

/// A webcam read on its own thread. Frames are stamped when they arrive (its clock starts when
/// the stream opens) and decoded (MJPEG or YUYV) to RGB there; when the reader falls behind,
/// frames that do not fit the two-frame queue are dropped.
pub struct CameraSource {
    rx: mpsc::Receiver<Result<TimedFrame, GazeError>>,
    label: String,
    stop: std::sync::Arc<std::sync::atomic::AtomicBool>,
}

impl CameraSource {
    /// Opens a camera. Typed errors: no camera at that index, permission, or a format problem.
    pub fn open(req: CameraRequest) -> Result<Self, GazeError> {
        use nokhwa::pixel_format::RgbFormat;
        use nokhwa::utils::{
            CameraFormat, CameraIndex, FrameFormat, RequestedFormat, RequestedFormatType,
            Resolution,
        };
        let cameras = list_cameras()?;
        if cameras.is_empty() {
            return Err(GazeError::NoCamera);
        }
        let (tx, rx) = mpsc::sync_channel(2);
        let (ready_tx, ready_rx) = mpsc::channel();
        let stop = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
        let stop_thread = stop.clone();
        std::thread::Builder::new()
            .name("camera".into())
            .spawn(move || {
                let want = CameraFormat::new(
                    Resolution::new(req.width, req.height),
                    FrameFormat::MJPEG,
                    req.fps,
                );
                let format = RequestedFormat::new::<RgbFormat>(RequestedFormatType::Closest(want));
                let opened =
                    nokhwa::Camera::new(CameraIndex::Index(req.index), format).and_then(|mut c| {
                        c.open_stream()?;
                        Ok(c)
                    });
                let mut cam = match opened {
                    Ok(c) => {
                        let _ = ready_tx.send(Ok(format!(
                            "camera {} ({}, {})",
                            req.index,
                            c.info().human_name(),
                            c.camera_format()
                        )));
                        c
                    }
                    Err(e) => {
                        let msg = e.to_string();
                        let err = if msg.contains("ermission") || msg.contains("EACCES") {
                            GazeError::CameraPermission(msg)
                        } else {
                            GazeError::Camera(msg)
                        };
                        let _ = ready_tx.send(Err(err));
                        return;
                    }
                };
                let start = Instant::now();
                while !stop_thread.load(std::sync::atomic::Ordering::Relaxed) {
                    let item = cam
                        .frame()
                        .and_then(|buf| {
                            let captured = Instant::now();
                            let t_s = captured.duration_since(start).as_secs_f64();
                            let img = buf.decode_image::<RgbFormat>()?;
                            Ok(TimedFrame {
                                frame: RgbFrame {
                                    width: img.width(),
                                    height: img.height(),
                                    data: img.into_raw(),
                                },
                                t_s,
                                captured,
                            })
                        })
                        .map_err(|e| {
                            GazeError::CameraDisconnected(format!("camera {}: {e}", req.index))
                        });
                    let failed = item.is_err();
                    match tx.try_send(item) {
                        Ok(()) | Err(mpsc::TrySendError::Full(_)) => {}
                        Err(mpsc::TrySendError::Disconnected(_)) => break,
                    }
                    if failed {
                        std::thread::sleep(Duration::from_millis(200));
                    }
                }
                let _ = cam.stop_stream();
            })
            .map_err(|e| GazeError::Camera(e.to_string()))?;
        let label = ready_rx
            .recv_timeout(Duration::from_secs(10))
            .map_err(|_| {
                GazeError::Camera(format!("camera {} did not start within 10 s", req.index))
            })??;
        Ok(Self { rx, label, stop })
    }
}

impl Drop for CameraSource {
    fn drop(&mut self) {
        self.stop.store(true, std::sync::atomic::Ordering::Relaxed);
    }
}

impl FrameSource for CameraSource {
    fn describe(&self) -> String {
        self.label.clone()
    }

    fn next_frame(&mut self) -> Option<Result<TimedFrame, GazeError>> {
        match self.rx.recv_timeout(Duration::from_secs(2)) {
            Ok(item) => Some(item),
            Err(mpsc::RecvTimeoutError::Timeout) => Some(Err(GazeError::Camera(
                "no frame for 2 s: camera disconnected?".into(),
            ))),
            Err(mpsc::RecvTimeoutError::Disconnected) => None,
        }
    }
}

/// One sample of a recorded stream: capture time and the features (`None` = no face).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct StreamSample {
    /// Capture time, s.
    pub t_s: f64,
    /// The frame's features, or `None` for "no face" (written `null`: the key must be there,
    /// so that a record without it is an error, not a frame with no face).
    #[serde(deserialize_with = "serde::Deserialize::deserialize")]
    pub features: Option<super::features::Features>,
}

/// The longest recorded stream accepted, s (a week): a later `t_s` is a broken file.
pub const MAX_STREAM_S: f64 = 7.0 * 24.0 * 3600.0;

/// Reads a recorded sample stream: the JSON that `gazerace gaze --json` writes (an array of
/// records with `t_s` and `features`; other fields are ignored). Refused, with the sample's
/// index: an empty stream, a time that is not within 0..[`MAX_STREAM_S`] or goes back, a
/// record without `features`, and features no face gives ([`Features::implausible`]).
///
/// [`Features::implausible`]: super::features::Features::implausible
pub fn load_stream(path: &Path) -> Result<Vec<StreamSample>, GazeError> {
    let text = std::fs::read_to_string(path).map_err(|source| GazeError::Io {
        path: path.to_owned(),
        source,
    })?;
    let bad = |message: String| GazeError::Stream {
        path: path.to_owned(),
        message,
    };
    let samples: Vec<StreamSample> = serde_json::from_str(&text)
        .map_err(|e| bad(format!("line {}, column {}: {e}", e.line(), e.column())))?;
    if samples.is_empty() {
        return Err(bad("no samples (an empty array)".into()));
    }
    for (i, s) in samples.iter().enumerate() {
        if !(0.0..=MAX_STREAM_S).contains(&s.t_s) {
            return Err(bad(format!(
                "sample {i}: t_s = {} (within 0..{MAX_STREAM_S} s)",
                s.t_s
            )));
        }
        if i > 0 && s.t_s < samples[i - 1].t_s {
            return Err(bad(format!("sample {i}: time goes back")));
        }
        if let Some(why) = s.features.as_ref().and_then(|f| f.implausible()) {
            return Err(bad(format!("sample {i}: {why}")));
        }
    }
    Ok(samples)
}
