//! Every WGSL file in `shaders/` parses and validates with naga, on the CPU
//! (no GPU needed), and every one is the source of a pipeline.

use handarm::draw::render::SHADERS;

/// What the renderer needs of a shader: it parses, validates with every
/// check naga has, and has both entry points; else the reason.
fn check(name: &str, source: &str) -> Result<(), String> {
    let module = naga::front::wgsl::parse_str(source)
        .map_err(|e| format!("{name}: {}", e.emit_to_string(source)))?;
    naga::valid::Validator::new(
        naga::valid::ValidationFlags::all(),
        naga::valid::Capabilities::default(),
    )
    .validate(&module)
    .map_err(|e| format!("{name}: {}", e.emit_to_string(source)))?;
    for stage in ["vs_main", "fs_main"] {
        if !module.entry_points.iter().any(|e| e.name == stage) {
            return Err(format!("{name} lacks {stage}"));
        }
    }
    Ok(())
}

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
        check(&name, &source).unwrap_or_else(|e| panic!("{e}"));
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
    // Each of the renderer's own shaders, broken three ways, fails the
    // check the test above runs: a syntax error, a type error in the
    // fragment stage, a missing entry point.
    for (name, source) in SHADERS {
        assert_eq!(check(name, source), Ok(()), "{name} as shipped");
        let fragment = "fn fs_main(in: VsOut) -> @location(0) vec4<f32> {";
        assert!(source.contains(fragment), "{name}: its fragment stage");
        let broken = [
            (
                "syntax",
                source.replacen(fragment, "fn fs_main(in: VsOut) -> {", 1),
            ),
            (
                "type",
                source.replacen(
                    fragment,
                    "fn fs_main(in: VsOut) -> @location(0) vec3<f32> {",
                    1,
                ),
            ),
            (
                "entry point",
                source.replacen("fn fs_main(", "fn fs_other(", 1),
            ),
        ];
        for (what, text) in broken {
            assert!(
                check(name, &text).is_err(),
                "{name} with a {what} error passed"
            );
        }
    }
}
