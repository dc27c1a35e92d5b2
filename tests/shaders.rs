//! Every WGSL file in `shaders/` parses and validates with naga, on the CPU
//! (no GPU needed), and every one is the source of a pipeline.

use handarm::draw::render::SHADERS;

#[test]
fn every_wgsl_file_validates() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/shaders");
    let mut seen = 0;
    for entry in std::fs::read_dir(dir).expect("shaders dir") {
        let path = entry.expect("entry").path();
        if path.extension().and_then(|e| e.to_str()) != Some("wgsl") {
            continue;
        }
        seen += 1;
        let name = path
            .file_name()
            .and_then(|n| n.to_str())
            .expect("name")
            .to_owned();
        let source = std::fs::read_to_string(&path).expect("read");
        let module = naga::front::wgsl::parse_str(&source)
            .unwrap_or_else(|e| panic!("{name}: {}", e.emit_to_string(&source)));
        naga::valid::Validator::new(
            naga::valid::ValidationFlags::all(),
            naga::valid::Capabilities::default(),
        )
        .validate(&module)
        .unwrap_or_else(|e| panic!("{name}: {}", e.emit_to_string(&source)));
        for stage in ["vs_main", "fs_main"] {
            assert!(
                module.entry_points.iter().any(|e| e.name == stage),
                "{name} lacks {stage}"
            );
        }
        let compiled = SHADERS.iter().find(|(n, _)| *n == name).map(|(_, s)| *s);
        assert_eq!(
            compiled,
            Some(source.as_str()),
            "{name} is not the source the renderer compiles"
        );
    }
    assert_eq!(seen, SHADERS.len(), "SHADERS and shaders/ differ");
}

#[test]
fn a_broken_shader_is_caught() {
    let source = "@fragment fn fs_main() -> @location(0) vec4<f32> { return vec3<f32>(1.0); }";
    let module = naga::front::wgsl::parse_str(source).expect("parses");
    let result = naga::valid::Validator::new(
        naga::valid::ValidationFlags::all(),
        naga::valid::Capabilities::default(),
    )
    .validate(&module);
    assert!(result.is_err(), "a type error must fail validation");
}
