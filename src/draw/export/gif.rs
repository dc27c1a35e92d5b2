//! Looping GIFs of rendered frames, written atomically
//! ([`super::files::AtomicFile`]).
//!
//! **GIF.** The drawing uses a known palette ([`crate::draw::scene::PALETTE`]), so
//! the GIF has one fixed global palette: every palette colour blended over
//! the background in 4 steps of alpha (what anti-aliased edges and faint
//! overlays produce), the ink outline over the fills it encloses in the
//! same steps, blended in linear light as the renderer blends, and a grey
//! ramp: 63 colours and the transparent index, so codes start at 7 bits.
//! An edge pixel is at most half a step of coverage off. Pixels are
//! quantised through a 64×64×64 lookup table filled as cells are first
//! met, so each distinct colour is searched for once per export, not per
//! frame. Each frame stores only the rectangle that changed since the
//! previous one, with the unchanged pixels inside it transparent (kept
//! from before); only the pixels whose colour changed are quantised at
//! all. Differencing, quantisation and LZW compression (the gif crate's,
//! `Frame::make_lzw_pre_encoded`) run on a worker thread while the next
//! frame renders; frames stream to disk, so memory stays bounded however long
//! the export. GIF delays are whole centiseconds, so frame delays
//! alternate ([`gif_delay_cs`]) to keep the average rate exact (24 fps: 4
//! and 5 cs).

use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::mpsc;
use std::thread::JoinHandle;

use super::files::{AtomicFile, ExportError, io_error};
use crate::draw::colour::{blend_over, to_u8};
use crate::draw::scene::{PALETTE, Palette};

/// Steps of alpha from the background to each drawing colour in the GIF's
/// palette.
const RAMP_STEPS: usize = 4;

/// Evenly spaced greys in the GIF's palette, black and white included.
const GREYS: usize = 16;

/// The GIF's global palette and the quantisation table into it.
#[derive(Debug, Clone)]
pub struct GifPalette {
    /// RGB triples, a power of two of them: the drawing colours, then the
    /// transparent index, then unused entries.
    pub rgb: Vec<u8>,
    /// How many of them are drawing colours.
    used: usize,
    /// The index no drawn colour maps to (the first after the drawing
    /// colours): pixels of a frame that did not change since the previous
    /// frame are written as this index, which GIF shows as "keep what is
    /// there" and LZW packs into almost nothing. Being the smallest free
    /// index keeps every index below 128, so LZW codes start at 8 bits,
    /// not 9.
    pub transparent: u8,
    /// Palette index per 6-bit RGB cell, filled on first use.
    lut: Vec<u16>,
}

impl GifPalette {
    /// The palette of `palette` drawn over its background.
    pub fn new(palette: &Palette) -> GifPalette {
        let bg = palette.background;
        let mut colours: Vec<[u8; 3]> = Vec::with_capacity(256);
        let mut add = |c: [u8; 3]| {
            if colours.len() < 255 && !colours.contains(&c) {
                colours.push(c);
            }
        };
        add([to_u8(bg[0]), to_u8(bg[1]), to_u8(bg[2])]);
        // Blended as the renderer blends (linear light, then encoded), so a
        // half-covered edge pixel finds its own colour in the palette.
        for c in palette.colours().iter().skip(1) {
            for step in 1..=RAMP_STEPS {
                add(blend_over(*c, step as f32 / RAMP_STEPS as f32, bg));
            }
        }
        // The outline's edge over the fills it encloses: without these an
        // edge pixel of the arm, half ink and half orange, would find its
        // nearest colour in an unrelated hue (a red dash along the arm).
        for fill in palette.outlined() {
            for step in 1..RAMP_STEPS {
                let over = blend_over(fill, 1.0, bg).map(|b| f32::from(b) / 255.0);
                add(blend_over(
                    palette.ink,
                    step as f32 / RAMP_STEPS as f32,
                    [over[0], over[1], over[2], 1.0],
                ));
            }
        }
        for g in 0..GREYS {
            add([(g * 255 / (GREYS - 1)) as u8; 3]);
        }
        let used = colours.len();
        // The transparent index, then up to a power of two (at least 4).
        let size = (used + 1).next_power_of_two().max(4);
        while colours.len() < size {
            colours.push([0, 0, 0]);
        }
        GifPalette {
            rgb: colours.into_iter().flatten().collect(),
            used,
            transparent: used as u8,
            lut: vec![UNFILLED; 1 << 18],
        }
    }

    /// The palette index of an RGB colour: the nearest palette colour to the
    /// centre of its 6-bit cell, looked up the first time the cell is met.
    #[inline]
    pub fn index(&mut self, r: u8, g: u8, b: u8) -> u8 {
        let cell = ((r as usize >> 2) << 12) | ((g as usize >> 2) << 6) | (b as usize >> 2);
        let hit = self.lut[cell];
        if hit != UNFILLED {
            return hit as u8;
        }
        let index = self.nearest(cell);
        self.lut[cell] = index as u16;
        index
    }

    fn nearest(&self, cell: usize) -> u8 {
        let bins = [(cell >> 12) & 63, (cell >> 6) & 63, cell & 63];
        // Cell 0 stands for 0 and cell 63 for 255, so pure black and pure
        // white (the background) map onto themselves.
        let centre: [i32; 3] = std::array::from_fn(|k| (bins[k] * 255 / 63) as i32);
        let mut best = (i32::MAX, 0u8);
        for (index, c) in self.rgb.chunks_exact(3).take(self.used).enumerate() {
            let d: i32 = (0..3).map(|k| (c[k] as i32 - centre[k]).pow(2)).sum();
            if d < best.0 {
                best = (d, index as u8);
            }
        }
        best.1
    }

    /// Quantises RGBA8 pixels into palette indices.
    pub fn quantise(&mut self, rgba: &[u8], out: &mut Vec<u8>) {
        out.clear();
        out.reserve(rgba.len() / 4);
        for p in rgba.chunks_exact(4) {
            out.push(self.index(p[0], p[1], p[2]));
        }
    }
}

/// Marks a quantisation cell not looked up yet.
const UNFILLED: u16 = u16::MAX;

/// A looping GIF written frame by frame on a worker thread.
pub struct GifWriter {
    path: PathBuf,
    size: [u32; 2],
    frames: usize,
    sender: Option<mpsc::SyncSender<Vec<u8>>>,
    /// Pixel buffers the worker is done with, to copy the next frames into.
    spare: mpsc::Receiver<Vec<u8>>,
    worker: Option<JoinHandle<Result<AtomicFile, ExportError>>>,
}

impl std::fmt::Debug for GifWriter {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("GifWriter")
            .field("path", &self.path)
            .field("frames", &self.frames)
            .finish()
    }
}

/// The delay of frame `k` of a GIF at `fps`, in hundredths of a second:
/// frame k ends at round(100 (k + 1) / fps) cs, so the delays alternate
/// (24 fps: 4, 4, 5, 4, 4, 4, …) and any n frames take 100 n / fps cs to within
/// one. At least 2 (most viewers slow anything shorter to 10), so above
/// 50 fps a GIF plays at 50.
pub fn gif_delay_cs(fps: f64, k: usize) -> u16 {
    let end_cs = |k: usize| (100.0 * k as f64 / fps).round();
    (end_cs(k + 1) - end_cs(k)).clamp(2.0, 65535.0) as u16
}

impl GifWriter {
    /// Starts a GIF at `path` of `size` px, `fps` frames per second, looping
    /// forever.
    pub fn create(path: &Path, size: [u32; 2], fps: f64) -> Result<GifWriter, ExportError> {
        let palette = GifPalette::new(&PALETTE);
        let to_u16 = |v: u32| {
            u16::try_from(v)
                .map_err(|_| io_error(path, format!("a GIF side is at most 65535 px, not {v}")))
        };
        let (w, h) = (to_u16(size[0])?, to_u16(size[1])?);
        let (guard, file) = AtomicFile::create(path)?;
        let gif_err = |e: gif::EncodingError| ExportError::Gif {
            path: path.display().to_string(),
            message: e.to_string(),
        };
        let mut encoder =
            gif::Encoder::new(BufWriter::new(file), w, h, &palette.rgb).map_err(gif_err)?;
        encoder.set_repeat(gif::Repeat::Infinite).map_err(gif_err)?;
        // Two frames in flight: the worker turns one into GIF while the
        // caller renders the next, and memory stays bounded.
        let (sender, receiver) = mpsc::sync_channel::<Vec<u8>>(2);
        let (give_back, spare) = mpsc::sync_channel::<Vec<u8>>(4);
        let worker_path = path.to_path_buf();
        let mut frames = FrameCoder::new(palette, size, fps);
        let worker = std::thread::Builder::new()
            .name("gif encoder".into())
            .spawn(move || -> Result<AtomicFile, ExportError> {
                let gif_err = |e: gif::EncodingError| ExportError::Gif {
                    path: worker_path.display().to_string(),
                    message: e.to_string(),
                };
                for rgba in receiver {
                    let (frame, done) = frames.code(rgba);
                    encoder
                        .write_lzw_pre_encoded_frame(&frame)
                        .map_err(gif_err)?;
                    // The caller may have stopped taking buffers back.
                    let _ = give_back.try_send(done);
                }
                let mut writer = encoder.into_inner().map_err(gif_err)?;
                writer.flush().map_err(|e| io_error(&worker_path, e))?;
                Ok(guard)
            })
            .map_err(|e| io_error(path, format!("cannot start the encoder thread: {e}")))?;
        Ok(GifWriter {
            path: path.to_path_buf(),
            size,
            frames: 0,
            sender: Some(sender),
            spare,
            worker: Some(worker),
        })
    }

    /// Adds a frame of RGBA8 pixels (the writer's size).
    pub fn push(&mut self, rgba: &[u8]) -> Result<(), ExportError> {
        let mut buffer = self.spare.try_recv().unwrap_or_default();
        buffer.clear();
        buffer.extend_from_slice(rgba);
        self.push_vec(buffer).map(drop)
    }

    /// Adds a frame of RGBA8 pixels (the writer's size), taking the
    /// buffer; returns a free buffer (one the writer is done with, or an
    /// empty one) to render the next frame into, so frames pass to the
    /// worker without a copy.
    pub fn push_vec(&mut self, rgba: Vec<u8>) -> Result<Vec<u8>, ExportError> {
        let [w, h] = self.size;
        let expected = w as usize * h as usize * 4;
        if rgba.len() != expected {
            return Err(io_error(
                &self.path,
                format!(
                    "frame {} has {} bytes; a {w}x{h} RGBA8 frame has {expected}",
                    self.frames,
                    rgba.len()
                ),
            ));
        }
        let sender = self
            .sender
            .as_ref()
            .ok_or_else(|| io_error(&self.path, "the writer is finished"))?;
        if sender.send(rgba).is_err() {
            // The worker stopped: its error is the one to report.
            return Err(self
                .join()
                .err()
                .unwrap_or_else(|| io_error(&self.path, "the encoder stopped")));
        }
        self.frames += 1;
        Ok(self.spare.try_recv().unwrap_or_default())
    }

    /// Frames pushed so far.
    pub fn frames(&self) -> usize {
        self.frames
    }

    fn join(&mut self) -> Result<AtomicFile, ExportError> {
        self.sender = None;
        match self.worker.take() {
            Some(handle) => handle
                .join()
                .map_err(|_| io_error(&self.path, "the encoder thread panicked"))?,
            None => Err(io_error(&self.path, "the writer is finished")),
        }
    }

    /// Finishes the file and moves it into place.
    pub fn finish(mut self) -> Result<(), ExportError> {
        self.join()?.commit()
    }
}

impl Drop for GifWriter {
    fn drop(&mut self) {
        // Unfinished: stop the worker; its AtomicFile deletes the partial file.
        self.sender = None;
        if let Some(handle) = self.worker.take() {
            let _ = handle.join();
        }
    }
}

/// Turns RGBA frames into GIF frames: quantised, cut to what changed since
/// the previous frame, LZW-compressed (the worker thread's job).
struct FrameCoder {
    palette: GifPalette,
    size: [u32; 2],
    fps: f64,
    frames: usize,
    /// The previous frame's pixels and palette indices (what the GIF shows
    /// after it); empty before the first frame.
    previous: Vec<u8>,
    indices: Vec<u8>,
    /// Scratch: the changed rectangle's indices, and each row's span of
    /// changed pixels.
    sub: Vec<u8>,
    spans: Vec<Option<(u32, u32)>>,
}

impl FrameCoder {
    fn new(palette: GifPalette, size: [u32; 2], fps: f64) -> FrameCoder {
        FrameCoder {
            palette,
            size,
            fps,
            frames: 0,
            previous: Vec::new(),
            indices: Vec::new(),
            sub: Vec::new(),
            spans: Vec::new(),
        }
    }

    /// Frame `rgba` as GIF, and the buffer it came in (now free).
    fn code(&mut self, rgba: Vec<u8>) -> (gif::Frame<'static>, Vec<u8>) {
        let [w, h] = self.size;
        let transparent = self.palette.transparent;
        self.sub.clear();
        let first = self.previous.is_empty();
        let (x0, y0, x1, y1) = if first {
            self.palette.quantise(&rgba, &mut self.indices);
            self.sub.extend_from_slice(&self.indices);
            (0, 0, w, h)
        } else {
            self.changed(&rgba)
        };
        let key = (!first).then_some(transparent);
        let mut frame = gif::Frame {
            left: x0 as u16,
            top: y0 as u16,
            width: (x1 - x0) as u16,
            height: (y1 - y0) as u16,
            buffer: std::borrow::Cow::Owned(self.sub.clone()),
            transparent: key,
            delay: gif_delay_cs(self.fps, self.frames),
            dispose: gif::DisposalMethod::Keep,
            ..gif::Frame::default()
        };
        frame.make_lzw_pre_encoded();
        self.frames += 1;
        (frame, std::mem::replace(&mut self.previous, rgba))
    }

    /// Fills `sub` with the rectangle of indices that changed since the
    /// previous frame, unchanged pixels in it transparent (a 1×1
    /// transparent frame if none did), and returns the rectangle. Only the
    /// pixels whose colour changed are quantised.
    fn changed(&mut self, rgba: &[u8]) -> (u32, u32, u32, u32) {
        let [w, _] = self.size;
        let transparent = self.palette.transparent;
        row_spans(&self.previous, rgba, 4, self.size, &mut self.spans);
        let Some((x0, y0, x1, y1)) = bounds(&self.spans) else {
            self.sub.push(transparent);
            return (0, 0, 1, 1);
        };
        let full = (x1 - x0) as usize;
        self.sub.resize(full * (y1 - y0) as usize, transparent);
        // Colours that changed may still fall on the same index: the
        // rectangle of changed indices is found as the pixels are coded.
        let (mut ix0, mut iy0, mut ix1, mut iy1) = (x1, y1, x0, y0);
        let pixel = |c: &[u8]| u32::from_ne_bytes([c[0], c[1], c[2], c[3]]);
        for y in y0..y1 {
            let Some((a, b)) = self.spans[y as usize] else {
                continue;
            };
            let span = (y * w + a) as usize..(y * w + b) as usize;
            let now = rgba[4 * span.start..4 * span.end].chunks_exact(4);
            let before = self.previous[4 * span.start..4 * span.end].chunks_exact(4);
            let shown = &mut self.indices[span];
            let out = (y - y0) as usize * full + (a - x0) as usize;
            let out = &mut self.sub[out..out + (b - a) as usize];
            for (x, (((now, before), shown), out)) in (a..).zip(now.zip(before).zip(shown).zip(out))
            {
                if pixel(now) != pixel(before) {
                    let q = self.palette.index(now[0], now[1], now[2]);
                    if q != *shown {
                        *shown = q;
                        *out = q;
                        (ix0, iy0) = (ix0.min(x), iy0.min(y));
                        (ix1, iy1) = (ix1.max(x + 1), iy1.max(y + 1));
                    }
                }
            }
        }
        if ix0 >= ix1 {
            self.sub.clear();
            self.sub.push(transparent);
            return (0, 0, 1, 1);
        }
        if (ix0, iy0, ix1, iy1) != (x0, y0, x1, y1) {
            // Crop to the changed indices, in place (rows move forward).
            let cut = (ix1 - ix0) as usize;
            let mut to = 0;
            for y in iy0..iy1 {
                let from = (y - y0) as usize * full + (ix0 - x0) as usize;
                self.sub.copy_within(from..from + cut, to);
                to += cut;
            }
            self.sub.truncate(to);
        }
        (ix0, iy0, ix1, iy1)
    }
}

/// For each row, the span of pixels [first, last + 1) that differ between
/// `a` and `b` (`bpp` bytes a pixel, rows of `size[0]`), or `None`.
fn row_spans(a: &[u8], b: &[u8], bpp: usize, size: [u32; 2], spans: &mut Vec<Option<(u32, u32)>>) {
    let stride = size[0] as usize * bpp;
    spans.clear();
    spans.extend(
        a.chunks_exact(stride)
            .zip(b.chunks_exact(stride))
            .take(size[1] as usize)
            .map(|(ra, rb)| {
                let first = first_difference(ra, rb)?;
                let last = last_difference(ra, rb).unwrap_or(first);
                Some(((first / bpp) as u32, (last / bpp) as u32 + 1))
            }),
    );
}

/// The rectangle (x0, y0, x1, y1), exclusive ends, that holds every span.
fn bounds(spans: &[Option<(u32, u32)>]) -> Option<(u32, u32, u32, u32)> {
    let y0 = spans.iter().position(Option::is_some)?;
    let y1 = spans.iter().rposition(Option::is_some).map_or(y0, |y| y) + 1;
    let (x0, x1) = spans[y0..y1]
        .iter()
        .flatten()
        .fold((u32::MAX, 0), |(x0, x1), &(a, b)| (x0.min(a), x1.max(b)));
    Some((x0, y0 as u32, x1, y1 as u32))
}

/// The bounding rectangle (x0, y0, x1, y1), exclusive ends, of the pixels
/// (`bpp` bytes each, rows of `size[0]`) that differ between `a` and `b`;
/// `None` if none do.
#[cfg(test)]
fn changed_rect(a: &[u8], b: &[u8], bpp: usize, size: [u32; 2]) -> Option<(u32, u32, u32, u32)> {
    let mut spans = Vec::new();
    row_spans(a, b, bpp, size, &mut spans);
    bounds(&spans)
}

/// 16 bytes as one number, to compare them in one step.
#[inline]
fn wide(c: &[u8]) -> u128 {
    u128::from_ne_bytes(c.try_into().expect("chunks of 16 bytes"))
}

/// The first byte where `a` and `b` (of one length) differ.
fn first_difference(a: &[u8], b: &[u8]) -> Option<usize> {
    let chunks = a.chunks_exact(16).zip(b.chunks_exact(16));
    let start = chunks
        .map(|(p, q)| wide(p) == wide(q))
        .position(|same| !same)
        .map_or(a.len() / 16 * 16, |k| 16 * k);
    a[start..]
        .iter()
        .zip(&b[start..])
        .position(|(p, q)| p != q)
        .map(|i| start + i)
}

/// The last byte where `a` and `b` (of one length) differ.
fn last_difference(a: &[u8], b: &[u8]) -> Option<usize> {
    let chunks = a.rchunks_exact(16).zip(b.rchunks_exact(16));
    let end = chunks
        .map(|(p, q)| wide(p) == wide(q))
        .position(|same| !same)
        .map_or(a.len() % 16, |k| a.len() - 16 * k);
    a[..end].iter().zip(&b[..end]).rposition(|(p, q)| p != q)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn palette_maps_its_own_colours_to_themselves() {
        let mut p = GifPalette::new(&PALETTE);
        // 63 drawing colours and the transparent index: 64 entries, so
        // every index fits 6 bits and LZW codes start at 7. One colour
        // more would double the table and widen every code by a bit.
        assert_eq!(p.used, 63);
        assert_eq!(p.rgb.len(), 3 * 64);
        assert_eq!(p.transparent as usize, p.used);
        for c in PALETTE.colours() {
            let (r, g, b) = (to_u8(c[0]), to_u8(c[1]), to_u8(c[2]));
            let i = p.index(r, g, b) as usize;
            let got = &p.rgb[3 * i..3 * i + 3];
            // 6-bit cells: within half a cell (2) of the colour itself.
            for (x, y) in got.iter().zip([r, g, b]) {
                assert!((*x as i32 - y as i32).abs() <= 2, "{c:?} -> {got:?}");
            }
        }
        assert_eq!(p.index(255, 255, 255), 0, "the background is index 0");
    }

    #[test]
    fn ramps_are_blended_in_linear_light() {
        let p = GifPalette::new(&PALETTE);
        let has = |c: [u8; 3]| p.rgb.chunks_exact(3).any(|x| x == c);
        for c in PALETTE.colours() {
            for step in 1..=RAMP_STEPS {
                let blend = blend_over(c, step as f32 / RAMP_STEPS as f32, PALETTE.background);
                assert!(
                    has(blend),
                    "{c:?} at {step}/{RAMP_STEPS}: {blend:?} missing"
                );
            }
        }
        for fill in PALETTE.outlined() {
            let under = blend_over(fill, 1.0, PALETTE.background).map(|b| f32::from(b) / 255.0);
            for step in 1..RAMP_STEPS {
                let alpha = step as f32 / RAMP_STEPS as f32;
                let blend = blend_over(PALETTE.ink, alpha, [under[0], under[1], under[2], 1.0]);
                assert!(
                    has(blend),
                    "ink at {alpha} over {fill:?}: {blend:?} missing"
                );
            }
        }
        // The ink (34, 34, 34) half over white, worked by hand: linear
        // 0.01600 / 2 + 1 / 2 = 0.50800, sRGB-encoded 0.7406 = 189. The
        // byte average (145) would be a visibly darker edge.
        assert!(has([189; 3]) && !has([145; 3]));
        // The spring blue half over white.
        let lin = |b: f32| crate::draw::colour::linear_from_srgb(b / 255.0);
        let mid = |b: f32| to_u8(crate::draw::colour::srgb_from_linear(0.5 * lin(b) + 0.5));
        assert!(has([mid(31.0), mid(119.0), mid(180.0)]));
        assert_eq!([mid(31.0), mid(119.0), mid(180.0)], [189, 202, 222]);
    }

    #[test]
    fn gif_delays_keep_the_average_rate() {
        let total = |fps: f64, n: usize| (0..n).map(|k| gif_delay_cs(fps, k) as u32).sum::<u32>();
        assert_eq!(total(24.0, 24), 100, "24 frames at 24 fps take one second");
        let delays: Vec<u16> = (0..6).map(|k| gif_delay_cs(24.0, k)).collect();
        assert_eq!(delays, [4, 4, 5, 4, 4, 4]);
        assert_eq!(total(24.0, 48), 200);
        assert_eq!(total(20.0, 8), 40, "20 fps: 5 cs each");
        assert!((0..8).all(|k| gif_delay_cs(20.0, k) == 5));
        // Other rates average right over a loop: within 1 cs of 100 n / fps.
        for fps in [12.0, 15.0, 23.976, 25.0, 29.97, 30.0, 33.0, 48.0] {
            for n in [1, 7, 24, 100, 1000] {
                let ideal = 100.0 * n as f64 / fps;
                let got = total(fps, n) as f64;
                assert!(
                    (got - ideal).abs() <= 1.0,
                    "{fps} fps, {n} frames: {got} cs"
                );
            }
        }
        // Above 50 fps the 2 cs floor holds.
        assert!((0..10).all(|k| gif_delay_cs(60.0, k) == 2));
        assert_eq!(gif_delay_cs(0.001, 0), 65535);
    }

    #[test]
    fn changed_rect_bounds_the_difference() {
        let a = vec![0u8; 20 * 10];
        let mut b = a.clone();
        b[3 * 20 + 5] = 1;
        b[6 * 20 + 12] = 1;
        assert_eq!(changed_rect(&a, &b, 1, [20, 10]), Some((5, 3, 13, 7)));
        assert_eq!(changed_rect(&a, &a, 1, [20, 10]), None);
        // Four bytes a pixel: a change in any byte marks that pixel.
        let a = vec![9u8; 4 * 7 * 5];
        let mut b = a.clone();
        b[4 * (2 * 7 + 6) + 3] = 0;
        assert_eq!(changed_rect(&a, &b, 4, [7, 5]), Some((6, 2, 7, 3)));
    }

    #[test]
    fn differences_are_found_at_every_offset() {
        // The search compares 16 bytes at a time from either end: every
        // position in and around a chunk, and the tails, are found.
        for len in [0, 1, 15, 16, 17, 31, 32, 33, 47, 64, 70] {
            let a = vec![7u8; len];
            assert_eq!(first_difference(&a, &a), None);
            assert_eq!(last_difference(&a, &a), None);
            for first in 0..len {
                for last in first..len {
                    let mut b = a.clone();
                    b[first] = 8;
                    b[last] = 9;
                    assert_eq!(first_difference(&a, &b), Some(first), "{len} {first}");
                    assert_eq!(last_difference(&a, &b), Some(last), "{len} {last}");
                }
            }
        }
    }

    #[test]
    fn frames_decode_to_their_quantised_pixels() {
        let dir = std::env::temp_dir().join(format!("handarm-gifframes-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("dir");
        let path = dir.join("x.gif");
        let (w, h) = (37usize, 23usize);
        let colours: Vec<[u8; 4]> = PALETTE
            .colours()
            .iter()
            .map(|c| [to_u8(c[0]), to_u8(c[1]), to_u8(c[2]), 255])
            .collect();
        let paint = |frame: &mut Vec<u8>, x: usize, y: usize, c: [u8; 4]| {
            frame[4 * (y * w + x)..4 * (y * w + x) + 4].copy_from_slice(&c);
        };
        let mut frames = Vec::new();
        let mut f = vec![255u8; 4 * w * h];
        for (x, y) in (3..9).flat_map(|x| (4..7).map(move |y| (x, y))) {
            paint(&mut f, x, y, colours[1]);
        }
        frames.push(f.clone());
        // Unchanged: a 1×1 transparent frame.
        frames.push(f.clone());
        // A colour changed within its quantisation cell: the index did not.
        paint(&mut f, 5, 5, [33, 34, 34, 255]);
        frames.push(f.clone());
        // The block moved, and the last pixel of the last row changed:
        // a rectangle reaching both ends.
        for (x, y) in (3..9).flat_map(|x| (4..7).map(move |y| (x, y))) {
            paint(&mut f, x, y, colours[0]);
            paint(&mut f, x + 10, y + 3, colours[5]);
        }
        paint(&mut f, w - 1, h - 1, colours[2]);
        frames.push(f.clone());
        // Everything changed, into colours between the palette's.
        let mut x = 0x2545_f491_4f6c_dd1du64;
        for px in f.chunks_exact_mut(4) {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            px[..3].copy_from_slice(&x.to_le_bytes()[..3]);
        }
        frames.push(f);
        let mut writer = GifWriter::create(&path, [w as u32, h as u32], 10.0).expect("create");
        for frame in &frames {
            writer.push(frame).expect("frame");
        }
        writer.finish().expect("finish");
        let mut palette = GifPalette::new(&PALETTE);
        let shown = shown_frames(&path);
        assert_eq!(shown.len(), frames.len());
        for (k, (frame, shown)) in frames.iter().zip(&shown).enumerate() {
            let want: Vec<u8> = frame
                .chunks_exact(4)
                .flat_map(|p| {
                    let i = usize::from(palette.index(p[0], p[1], p[2]));
                    [
                        palette.rgb[3 * i],
                        palette.rgb[3 * i + 1],
                        palette.rgb[3 * i + 2],
                    ]
                })
                .collect();
            assert!(*shown == want, "frame {k} is not its quantised pixels");
        }
        // A frame of the wrong size is refused, naming the sizes.
        let mut writer = GifWriter::create(&path, [4, 4], 10.0).expect("create");
        let e = writer.push(&[0u8; 60]).expect_err("60 bytes");
        assert!(
            e.to_string()
                .contains("has 60 bytes; a 4x4 RGBA8 frame has 64"),
            "{e}"
        );
        drop(writer);
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn unfinished_files_leave_nothing_behind() {
        let dir = std::env::temp_dir().join(format!("handarm-atomic-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("dir");
        let path = dir.join("x.gif");
        {
            let mut w = GifWriter::create(&path, [4, 4], 10.0).expect("create");
            w.push(&[255u8; 64]).expect("frame");
            // Dropped without finish.
        }
        assert!(!path.exists());
        assert_eq!(
            std::fs::read_dir(&dir).expect("dir").count(),
            0,
            "no temporary file left"
        );
        let mut w = GifWriter::create(&path, [4, 4], 10.0).expect("create");
        w.push(&[255u8; 64]).expect("frame");
        w.finish().expect("finish");
        assert!(path.exists());
        std::fs::remove_dir_all(&dir).ok();
    }

    /// Decodes a GIF into its frames as shown (each frame's transparent
    /// pixels keep what the previous frames left), RGB.
    fn shown_frames(path: &Path) -> Vec<Vec<u8>> {
        let mut options = gif::DecodeOptions::new();
        options.set_color_output(gif::ColorOutput::RGBA);
        let mut d = options
            .read_info(std::fs::File::open(path).expect("open"))
            .expect("a GIF");
        let w = usize::from(d.width());
        let mut canvas = vec![0u8; w * usize::from(d.height()) * 3];
        let mut frames = Vec::new();
        while let Some(f) = d.read_next_frame().expect("a frame") {
            let (fw, left, top) = (
                usize::from(f.width),
                usize::from(f.left),
                usize::from(f.top),
            );
            for (i, px) in f.buffer.chunks_exact(4).enumerate() {
                if px[3] != 0 {
                    let at = 3 * ((top + i / fw) * w + left + i % fw);
                    canvas[at..at + 3].copy_from_slice(&px[..3]);
                }
            }
            frames.push(canvas.clone());
        }
        frames
    }
}
