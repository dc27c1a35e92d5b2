//! Helpers shared by the binary's integration tests: run it, and check
//! what it prints.
#![allow(dead_code, reason = "each test file uses its own subset")]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

pub fn run(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_handarm-headless"))
        .args(args)
        .output()
        .expect("the binary runs")
}

pub fn stdout(args: &[&str]) -> String {
    let out = run(args);
    assert!(
        out.status.success(),
        "{args:?} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).expect("utf-8")
}

/// Runs a command that must fail on user input: exit code 2, nothing on
/// stdout, one line on stderr, no panic. Returns that line.
pub fn user_error(args: &[&str]) -> String {
    let out = run(args);
    assert_eq!(out.status.code(), Some(2), "{args:?}");
    assert!(out.stdout.is_empty(), "{args:?} wrote to stdout");
    let err = String::from_utf8(out.stderr).expect("utf-8");
    assert!(
        !err.contains("panicked") && !err.contains("RUST_BACKTRACE"),
        "{err}"
    );
    assert_eq!(
        err.trim_end().lines().count(),
        1,
        "one line expected: {err}"
    );
    err.trim_end().to_owned()
}

pub fn temp_file(name: &str, text: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("handarm-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let path = dir.join(name);
    std::fs::write(&path, text).expect("write");
    path
}

/// Decodes a GIF into full RGBA frames (composited: transparent pixels of
/// a frame keep what the previous frames left), with each frame's delay.
pub fn decode_gif(path: &Path) -> (u16, u16, bool, Vec<(u16, Vec<u8>)>) {
    let mut options = gif::DecodeOptions::new();
    options.set_color_output(gif::ColorOutput::RGBA);
    let mut decoder = options
        .read_info(std::fs::File::open(path).expect("open"))
        .expect("a GIF");
    let (w, h) = (decoder.width(), decoder.height());
    let looping = decoder.repeat() == gif::Repeat::Infinite;
    let mut canvas = vec![0u8; w as usize * h as usize * 4];
    let mut frames = Vec::new();
    while let Some(frame) = decoder.read_next_frame().expect("frame") {
        for y in 0..frame.height as usize {
            for x in 0..frame.width as usize {
                let src = (y * frame.width as usize + x) * 4;
                if frame.buffer[src + 3] == 0 {
                    continue;
                }
                let dst = ((y + frame.top as usize) * w as usize + x + frame.left as usize) * 4;
                canvas[dst..dst + 4].copy_from_slice(&frame.buffer[src..src + 4]);
            }
        }
        frames.push((frame.delay, canvas.clone()));
    }
    (w, h, looping, frames)
}

/// How far a decoded GIF frame is from the PNG of the same frame, in
/// 8-bit levels.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrameError {
    /// The mean absolute error of a channel (R, G, B), over every pixel.
    pub mean: f64,
    /// A pixel's error is its largest channel error; this is the largest
    /// left after ignoring the worst 0.1 % of pixels (the 99.9th
    /// percentile), so a few pixels of colours the palette lacks (blends
    /// of overlapping shapes) do not decide it, but a wrong region does.
    pub p999: u8,
    /// The largest pixel error.
    pub max: u8,
}

/// Mean absolute error per channel of a GIF frame against the PNG of the
/// same frame, both RGBA8 of one size.
pub fn frame_error(gif: &[u8], png: &[u8]) -> FrameError {
    assert_eq!(gif.len(), png.len(), "one size");
    let mut sum = 0u64;
    let mut pixels: Vec<u8> = gif
        .chunks_exact(4)
        .zip(png.chunks_exact(4))
        .map(|(g, p)| {
            let e = [0, 1, 2].map(|c| g[c].abs_diff(p[c]));
            sum += e.iter().map(|&x| u64::from(x)).sum::<u64>();
            e.into_iter().max().unwrap_or(0)
        })
        .collect();
    pixels.sort_unstable();
    let n = pixels.len();
    FrameError {
        mean: sum as f64 / (3 * n) as f64,
        p999: pixels[(n - 1) * 999 / 1000],
        max: pixels[n - 1],
    }
}

/// Bounds on a GIF frame's error against the PNG of the same frame.
#[derive(Debug, Clone, Copy)]
pub struct Bounds {
    /// On [`FrameError::mean`].
    pub mean: f64,
    /// On [`FrameError::p999`].
    pub p999: u8,
}

impl Bounds {
    /// For pictures of 640x480 and more, from the exporter's palette (4
    /// steps of alpha per colour: an edge pixel's coverage is at most 1/8
    /// off) as measured on `render --mode 1` at 800x600: mean up to 0.17
    /// levels, 99.9th percentile up to 28 (blends of overlapping shapes
    /// the palette lacks); on the figures' 640x480 GIFs: 0.21 and 31. A frame against its neighbour's PNG, or frames
    /// quantised without the arm's colours, are far outside (see
    /// `gif_frames_match_the_pngs_of_the_same_frames` in render_cli.rs).
    pub const FULL_SIZE: Bounds = Bounds {
        mean: 0.35,
        p999: 40,
    };

    /// For the tests' small pictures (160x120 to 240x180), where edges
    /// are a larger part of the picture and 0.1 % of it is a few pixels:
    /// measured mean up to 0.51, 99.9th percentile up to 50.
    pub const SMALL: Bounds = Bounds {
        mean: 0.7,
        p999: 60,
    };

    /// Whether an error is within the bounds.
    pub fn hold(self, e: FrameError) -> bool {
        e.mean <= self.mean && e.p999 <= self.p999
    }
}

/// The RGBA8 pixels of every frame in a directory of PNG frames.
pub fn png_frames(dir: &Path, count: usize) -> Vec<Vec<u8>> {
    (0..count)
        .map(|k| {
            image::open(dir.join(format!("frame_{k:04}.png")))
                .expect("png")
                .to_rgba8()
                .into_raw()
        })
        .collect()
}

/// Checks every frame of a GIF against the PNGs of the same frames in
/// `pngs` (`frame_0000.png`, …): each within `bounds`. Returns the
/// errors, frame by frame.
pub fn check_gif_against_pngs(gif: &Path, pngs: &Path, bounds: Bounds) -> Vec<FrameError> {
    let (_, _, _, frames) = decode_gif(gif);
    let pngs = png_frames(pngs, frames.len());
    let errors: Vec<FrameError> = frames
        .iter()
        .zip(&pngs)
        .map(|((_, rgba), png)| frame_error(rgba, png))
        .collect();
    for (k, e) in errors.iter().enumerate() {
        assert!(bounds.hold(*e), "{}: frame {k}: {e:?}", gif.display());
    }
    errors
}

/// The worst mean and 99.9th percentile of `errors`.
pub fn worst(errors: &[FrameError]) -> (f64, u8) {
    errors
        .iter()
        .fold((0.0, 0), |(m, p), e| (e.mean.max(m), e.p999.max(p)))
}
