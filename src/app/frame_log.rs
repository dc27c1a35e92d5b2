//! The explorer's frame times (`--frame-times`, `HANDARM_FRAME_TIMES=1`):
//! each frame's interval and work, and what share of the window it
//! repainted, summed up when the window closes.

use std::time::Duration;

use handarm::draw::number::fixed;

/// Frame times: the interval between frames (what sets the frame rate) and
/// the work inside one (UI, solve, scene, render, present); and the share
/// of the window each frame repainted.
#[derive(Debug, Default)]
pub(super) struct FrameLog {
    intervals_ms: Vec<f64>,
    work_ms: Vec<f64>,
    repainted_percent: Vec<f64>,
}

impl FrameLog {
    pub(super) fn record(
        &mut self,
        interval: Option<Duration>,
        work: Duration,
        (size_px, repainted_px): ([u32; 2], u64),
        print: bool,
    ) {
        let work_ms = work.as_secs_f64() * 1e3;
        self.work_ms.push(work_ms);
        let screen = f64::from(size_px[0]) * f64::from(size_px[1]);
        self.repainted_percent
            .push(100.0 * repainted_px as f64 / screen.max(1.0));
        if let Some(i) = interval {
            let i_ms = i.as_secs_f64() * 1e3;
            self.intervals_ms.push(i_ms);
            if print {
                eprintln!(
                    "frame {}: interval {} ms, work {} ms",
                    self.work_ms.len(),
                    fixed(i_ms, 2),
                    fixed(work_ms, 2)
                );
            }
        }
    }

    pub(super) fn summary(&self) {
        // The first frames build pipelines and fonts: leave out the first 5.
        let stats = |v: &[f64]| -> String {
            let mut s: Vec<f64> = v.iter().skip(5).copied().collect();
            if s.is_empty() {
                return "no frames".to_string();
            }
            s.sort_by(f64::total_cmp);
            let mean = s.iter().sum::<f64>() / s.len() as f64;
            let pct = |p: f64| s[((s.len() - 1) as f64 * p).round() as usize];
            format!(
                "mean {} ms, median {}, p95 {}, max {} ({} frames)",
                fixed(mean, 2),
                fixed(pct(0.5), 2),
                fixed(pct(0.95), 2),
                fixed(pct(1.0), 2),
                s.len()
            )
        };
        let fps = {
            let s: Vec<f64> = self.intervals_ms.iter().skip(5).copied().collect();
            if s.is_empty() {
                0.0
            } else {
                1e3 * s.len() as f64 / s.iter().sum::<f64>()
            }
        };
        eprintln!(
            "handarm frame times: interval {}; {} fps",
            stats(&self.intervals_ms),
            fixed(fps, 1)
        );
        eprintln!("handarm frame times: work {}", stats(&self.work_ms));
        let shown = self.repainted_percent.iter().skip(5);
        let n = shown.len().max(1) as f64;
        eprintln!(
            "handarm frame times: repainted {} % of the window on average",
            fixed(shown.sum::<f64>() / n, 1)
        );
    }
}
