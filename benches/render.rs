//! Benchmark of the exporter end to end: 120 frames of the report's mode 1
//! at 800x600, rendered on the GPU, read back, quantised and encoded as a
//! GIF. Needs a GPU adapter (lavapipe will do); without one it says so and
//! measures nothing.

use criterion::{Criterion, criterion_group, criterion_main};
use handarm::draw::export::movie::Exporter;
use handarm::draw::render::Gpu;
use handarm::draw::scene::ViewOptions;
use handarm::draw::scene::animate::{ModeAnimation, ModeMotion, UNIT_PEAK_M};
use handarm::draw::scene::drawing::ModelDrawing;
use handarm::draw::scene::shown::Shown;
use handarm::physics::modal::network_modes;
use handarm::physics::network::builtin;
use handarm::physics::network::linear::Linear;

fn gif_export(c: &mut Criterion) {
    let gpu = match Gpu::headless() {
        Ok(g) => g,
        Err(e) => {
            eprintln!("render benchmark skipped: {e}");
            return;
        }
    };
    eprintln!("adapter: {} ({:?})", gpu.info.name, gpu.info.backend);
    let network = builtin::load("report").expect("built-in").network("report");
    let lin = Linear::new(&network);
    let modes = network_modes(&lin).expect("solves");
    let anim = ModeAnimation::of_mode(&lin, &modes, 1, ModeMotion::Undamped).expect("mode 1");
    let path = std::env::temp_dir().join(format!("handarm-bench-{}.gif", std::process::id()));
    let frames = 120;
    let mut group = c.benchmark_group("render");
    group.sample_size(10);
    group.bench_function("mode 1, 120 frames 800x600, GIF", |b| {
        b.iter(|| {
            // Built inside the loop: the measured job is the whole export,
            // target included (the pipelines are built once per device, on
            // the first iteration).
            let mut exporter = Exporter::of(
                &gpu,
                ModelDrawing::new(network.clone()),
                ViewOptions::default(),
                0.035 / UNIT_PEAK_M,
                [800, 600],
            )
            .expect("exporter");
            exporter
                .write_gif(
                    &path,
                    frames,
                    24.0,
                    |k| {
                        // The captions `handarm-headless render --mode 1` writes.
                        let t = anim.loop_s() * k as f64 / frames as f64;
                        let caption = vec![
                            "preset `report`: undamped mode 1".to_owned(),
                            "ω = 104.30 rad/s, f = 16.600 Hz".to_owned(),
                            format!(
                                "shape scaled to 35 mm peak, phase {:.0}°, t = {:.2} ms",
                                (anim.lambda.im * t).to_degrees(),
                                t * 1e3
                            ),
                        ];
                        Shown::plain(anim.pose_at(t), caption)
                    },
                    || {},
                )
                .expect("export");
        })
    });
    group.finish();
    if let Ok(meta) = std::fs::metadata(&path) {
        eprintln!("GIF size: {} bytes", meta.len());
    }
    std::fs::remove_file(&path).ok();
}

criterion_group!(benches, gif_export);
criterion_main!(benches);
