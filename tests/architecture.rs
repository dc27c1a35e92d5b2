//! ARCHITECTURE.md's invariants on imports, checked on the source:
//!
//! - the layers run one way: `physics` imports neither `hav`, `draw` nor
//!   `app`; `hav` imports neither `draw` nor `app`; `draw` imports no
//!   `app`;
//! - the drawing stages import downhill: scene building (`draw/scene/`,
//!   `draw/figure/`, `number`, `font`, `colour`) imports no GPU, vector
//!   or file stage, and the GPU stage (`draw/render/`) none of the latter;
//!   the renderer imports nothing of the physics or the explorer;
//! - `src/app/` imports in the order ARCHITECTURE.md gives;
//! - no file-level import cycle: the graph of imports between the files
//!   of `src/` and `headless/src/` has no cycle;
//! - each layer names only its crates (no window crate outside `src/app/`),
//!   and `handarm-headless` takes the library without the `gui` feature.
//!
//! An import is every path to another file: a `use` statement, and a
//! path in code that starts at `crate::`, `self::`, `super::` (any number)
//! or `handarm::` (the library by name, from the explorer and
//! `handarm-headless`), such as `super::hav::show(ui)`. Comments,
//! string and character literals and `#[cfg(test)]` inline modules are
//! not read: test code imports nothing (a test module in a file of its
//! own is a file like any other: nothing imports it back). A `pub use`
//! re-export is a facade, not a dependency, and is left out of the cycle
//! check. A path is resolved to the deepest file module it names
//! (`crate::physics::network::linear::Linear` → `physics/network/linear.rs`),
//! `super::` and `self::` from the importing file's module, and a path
//! that starts at a child module's bare name (`fast::damped_roots` in
//! `modal.rs`) from the file that declares the child.
//!
//! And the rules beside them: no function over 120 lines, no format
//! string that fixes a precision past `draw::number`, no clock outside
//! the explorer, no hashed collection that could be iterated into output,
//! no GPU test that skips in CI, and every file written atomically.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

type Module = Vec<String>;

/// Every `.rs` file below `dir`.
fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).expect("read dir") {
        let path = entry.expect("entry").path();
        if path.is_dir() {
            walk(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

/// The module key of `handarm-headless`'s crate root: its files are
/// `[HEADLESS, …]` (a name no Rust module can have), the library's are
/// keyed from its root `[]`.
const HEADLESS: &str = "handarm-headless";

/// Every file module: the library's (`src/`, with `src/app/`, whose
/// `crate::app::…` names the same files) and `handarm-headless`'s
/// (`headless/src/`, below [`HEADLESS`]). `src/main.rs`, the explorer's
/// root, is left out: it shares the library's key `[]`, and no file can
/// import it back (it holds `mod app;` and `main` only).
fn modules() -> BTreeMap<Module, PathBuf> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut out = BTreeMap::new();
    for (dir, prefix, skip_main) in [("src", None, true), ("headless/src", Some(HEADLESS), false)] {
        let src = root.join(dir);
        let mut files = Vec::new();
        walk(&src, &mut files);
        for path in files {
            let rel = path
                .strip_prefix(&src)
                .expect("under src")
                .with_extension("");
            let mut module: Module = prefix.map(str::to_owned).into_iter().collect();
            let depth = rel.components().count();
            module.extend(
                rel.components()
                    .map(|c| c.as_os_str().to_string_lossy().into_owned()),
            );
            match module.last().map(String::as_str) {
                Some("mod") => {
                    module.pop();
                }
                Some("lib" | "main") if depth == 1 => {
                    if skip_main && module.last().map(String::as_str) == Some("main") {
                        continue;
                    }
                    module.pop();
                }
                _ => {}
            }
            out.insert(module, path);
        }
    }
    // A file named by `#[path = "file.rs"] mod name;` is the module
    // `name` of the file that says so (`app/canvas_tests.rs` is
    // `app::canvas::tests`), so its `super::` starts there.
    let mut renamed = Vec::new();
    for (module, path) in &out {
        let text = std::fs::read_to_string(path).expect("read");
        let mut lines = text.lines().map(str::trim);
        while let Some(line) = lines.next() {
            let Some(file) = line
                .strip_prefix("#[path = \"")
                .and_then(|r| r.strip_suffix("\"]"))
            else {
                continue;
            };
            let name = lines.next().and_then(|l| {
                let l = l.trim_start_matches("pub ");
                l.strip_prefix("mod ")?.strip_suffix(';')
            });
            if let (Some(name), Some(dir)) = (name, path.parent()) {
                let mut key = module.clone();
                key.push(name.to_owned());
                renamed.push((dir.join(file), key));
            }
        }
    }
    for (file, key) in renamed {
        out.retain(|_, p| *p != file);
        out.insert(key, file);
    }
    out
}

/// `text` as the compiler's paths see it: comments (`//`, `///`, `//!`,
/// nested `/* */`), string literals (plain, byte, C and raw, any number of
/// `#`) and character literals blanked to spaces, newlines kept; and each
/// `#[cfg(test)]` inline module (`mod NAME { … }`) blanked whole, so test
/// code imports nothing. (A test module in a file of its own,
/// `#[cfg(test)] mod tests;`, is a file module like any other: it imports,
/// and nothing imports it.)
fn code(text: &str) -> String {
    let c: Vec<char> = text.chars().collect();
    let mut out: Vec<char> = Vec::with_capacity(c.len());
    let blank = |ch: char| if ch == '\n' { '\n' } else { ' ' };
    let ident = |ch: char| ch.is_alphanumeric() || ch == '_';
    let mut i = 0;
    while i < c.len() {
        let end = if c[i..].starts_with(&['/', '/']) {
            c[i..]
                .iter()
                .position(|&ch| ch == '\n')
                .map_or(c.len(), |n| i + n)
        } else if c[i..].starts_with(&['/', '*']) {
            let (mut depth, mut j) = (0, i);
            while j < c.len() {
                if c[j..].starts_with(&['/', '*']) {
                    depth += 1;
                    j += 2;
                } else if c[j..].starts_with(&['*', '/']) {
                    depth -= 1;
                    j += 2;
                    if depth == 0 {
                        break;
                    }
                } else {
                    j += 1;
                }
            }
            j.min(c.len())
        } else if ident(c[i]) {
            // A word, or the prefix of a literal: b"…", c"…", r#"…"#, b'x'.
            let n = c[i..].iter().take_while(|&&ch| ident(ch)).count();
            let word: String = c[i..i + n].iter().collect();
            let after = i + n;
            let hashes = c[after..].iter().take_while(|&&ch| ch == '#').count();
            let quote = c.get(after + hashes) == Some(&'"');
            let raw = matches!(word.as_str(), "r" | "br" | "cr") && quote;
            if raw {
                // From the opening quote to `"` and as many `#`.
                let close: Vec<char> = std::iter::once('"')
                    .chain(std::iter::repeat_n('#', hashes))
                    .collect();
                let body = after + hashes + 1;
                let stop = (body..c.len())
                    .find(|&j| c[j..].starts_with(&close))
                    .map_or(c.len(), |j| j + close.len());
                out.extend(c[i..after].iter());
                out.extend(c[after..stop].iter().map(|&ch| blank(ch)));
                i = stop;
                continue;
            }
            // A word (`b"…"`, `c"…"`: the prefix, the string blanked next).
            out.extend(c[i..after].iter());
            i = after;
            continue;
        } else if c[i] == '"' {
            let mut j = i + 1;
            while j < c.len() && c[j] != '"' {
                j += if c[j] == '\\' { 2 } else { 1 };
            }
            (j + 1).min(c.len())
        } else if c[i] == '\'' && c.get(i + 1) == Some(&'\\') {
            // '\n', '\'', '\u{…}': to the next quote after the escaped one.
            (i + 3..c.len())
                .find(|&j| c[j] == '\'')
                .map_or(c.len(), |j| j + 1)
        } else if c[i] == '\'' && c.get(i + 2) == Some(&'\'') {
            i + 3
        } else {
            // Code, a lifetime's quote among it.
            out.push(c[i]);
            i += 1;
            continue;
        };
        out.extend(c[i..end].iter().map(|&ch| blank(ch)));
        i = end;
    }
    blank_test_modules(&mut out);
    out.into_iter().collect()
}

/// Blanks each `#[cfg(test)]` inline module of `code` (comments and
/// literals already blank, so its braces match).
fn blank_test_modules(code: &mut [char]) {
    let attr: Vec<char> = "#[cfg(test)]".chars().collect();
    let mut i = 0;
    while i + attr.len() <= code.len() {
        if !code[i..].starts_with(&attr) {
            i += 1;
            continue;
        }
        let start = i;
        i += attr.len();
        // Further attributes, then `[pub[(…)]] mod NAME`.
        let text: String = code[i..].iter().collect();
        let mut rest = text.trim_start();
        while rest.starts_with("#[") {
            rest = rest.split_once(']').map_or("", |(_, r)| r).trim_start();
        }
        if let Some(r) = rest.strip_prefix("pub") {
            rest = r.trim_start();
            if rest.starts_with('(') {
                rest = rest.split_once(')').map_or("", |(_, r)| r).trim_start();
            }
        }
        let Some(r) = rest.strip_prefix("mod ") else {
            continue;
        };
        let r = r.trim_start_matches(|ch: char| ch.is_alphanumeric() || ch == '_' || ch == ' ');
        let r = r.trim_start();
        if !r.starts_with('{') {
            continue; // `mod tests;`: a file of its own
        }
        let open = i + (text.chars().count() - r.chars().count());
        let mut depth = 0;
        let mut end = code.len();
        for (j, &ch) in code.iter().enumerate().skip(open) {
            match ch {
                '{' => depth += 1,
                '}' => {
                    depth -= 1;
                    if depth == 0 {
                        end = j + 1;
                        break;
                    }
                }
                _ => {}
            }
        }
        for ch in &mut code[start..end] {
            if *ch != '\n' {
                *ch = ' ';
            }
        }
        i = end;
    }
}

/// Every path of `text` to a module, outside comments, literals and test
/// modules: each `use` statement, whole (`true` where it is a re-export,
/// `pub use`, `pub(crate) use`, …), and each path in code that starts at
/// `crate`, `self`, `super` or `handarm` (the library by name, as the
/// explorer and `handarm-headless` write it): `super::hav::show(ui)`
/// as `super::hav::show`. Paths without spaces.
fn paths(text: &str) -> Vec<(bool, String)> {
    paths_in(text, &BTreeSet::new())
}

/// As [`paths`], and the paths in code that start at the bare name of one
/// of `children`, the file's child modules (`fast::damped_roots`).
fn paths_in(text: &str, children: &BTreeSet<String>) -> Vec<(bool, String)> {
    paths_from(text, |w| {
        matches!(w, "crate" | "self" | "super" | "handarm") || children.contains(w)
    })
}

/// The names of the file modules directly below `module`.
fn children(modules: &BTreeMap<Module, PathBuf>, module: &Module) -> BTreeSet<String> {
    modules
        .keys()
        .filter(|m| m.len() == module.len() + 1 && m.starts_with(module))
        .filter_map(|m| m.last().cloned())
        .collect()
}

/// As [`paths`], the paths in code being those that start at a word
/// `start` accepts.
fn paths_from(text: &str, start: impl Fn(&str) -> bool) -> Vec<(bool, String)> {
    let code: Vec<char> = code(text).chars().collect();
    let ident = |ch: char| ch.is_alphanumeric() || ch == '_';
    let word_at = |i: usize| -> String { code[i..].iter().take_while(|&&ch| ident(ch)).collect() };
    let mut out = Vec::new();
    let mut i = 0;
    while i < code.len() {
        if !ident(code[i]) {
            i += 1;
            continue;
        }
        let word = word_at(i);
        let starts_path = i == 0 || (!ident(code[i - 1]) && code[i - 1] != ':');
        let next = code[i + word.chars().count()..]
            .iter()
            .find(|ch| !ch.is_whitespace());
        if word == "use" && starts_path && next != Some(&'<') {
            // `use …;` (not `impl Trait + use<'a>`).
            let before: String = code[..i].iter().collect();
            let before = before.trim_end();
            let before = match before.strip_suffix(')') {
                Some(b) => b.rsplit_once('(').map_or(b, |(b, _)| b).trim_end(),
                None => before,
            };
            let reexport = before
                .strip_suffix("pub")
                .is_some_and(|b| !b.ends_with(ident));
            let end = (i..code.len())
                .find(|&j| code[j] == ';')
                .unwrap_or(code.len());
            let path: String = code[i + 3..end]
                .iter()
                .filter(|c| !c.is_whitespace())
                .collect();
            out.push((reexport, path));
            i = end;
            continue;
        }
        if starts_path && start(&word) {
            // Segments joined by `::` (spaces and line breaks allowed),
            // up to what is not a name (`(`, `<`, `{`, `;`).
            let mut segments = vec![word.clone()];
            let mut j = i + word.chars().count();
            loop {
                let mut k = j;
                while k < code.len() && code[k].is_whitespace() {
                    k += 1;
                }
                if !code[k..].starts_with(&[':', ':']) {
                    break;
                }
                k += 2;
                while k < code.len() && code[k].is_whitespace() {
                    k += 1;
                }
                let name = if k < code.len() {
                    word_at(k)
                } else {
                    String::new()
                };
                if name.is_empty() {
                    break;
                }
                j = k + name.chars().count();
                segments.push(name);
            }
            if segments.len() > 1 {
                out.push((false, segments.join("::")));
            }
            i = j;
            continue;
        }
        i += word.chars().count();
    }
    out
}

/// `a::{b, c::{d, e}}` as `a::b`, `a::c::d`, `a::c::e`.
fn expand(path: &str) -> Vec<String> {
    let Some(open) = path.find('{') else {
        return vec![path.to_owned()];
    };
    let mut depth = 0;
    let mut close = open;
    for (i, c) in path.char_indices().skip(open) {
        match c {
            '{' => depth += 1,
            '}' => {
                depth -= 1;
                if depth == 0 {
                    close = i;
                    break;
                }
            }
            _ => {}
        }
    }
    let (prefix, inner, suffix) = (&path[..open], &path[open + 1..close], &path[close + 1..]);
    let mut parts = Vec::new();
    let (mut depth, mut start) = (0, 0);
    for (i, c) in inner.char_indices() {
        match c {
            '{' => depth += 1,
            '}' => depth -= 1,
            ',' if depth == 0 => {
                parts.push(&inner[start..i]);
                start = i + 1;
            }
            _ => {}
        }
    }
    parts.push(&inner[start..]);
    parts
        .into_iter()
        .filter(|p| !p.is_empty())
        .flat_map(|p| expand(&format!("{prefix}{p}{suffix}")))
        .collect()
}

/// The file module a path from `from` names, if it is in this crate.
fn resolve(modules: &BTreeMap<Module, PathBuf>, from: &Module, path: &str) -> Option<Module> {
    let mut segments = path.split("::").peekable();
    let mut full: Module = match *segments.peek()? {
        // The crate `from` is in: the library (and the explorer, whose
        // `crate::app` is `src/app/`), or `handarm-headless`.
        "crate" => {
            segments.next();
            from.first()
                .filter(|m| *m == HEADLESS)
                .into_iter()
                .cloned()
                .collect()
        }
        // The library by name, from the explorer or `handarm-headless`.
        "handarm" => {
            segments.next();
            Vec::new()
        }
        "self" => {
            segments.next();
            from.clone()
        }
        "super" => {
            let mut base = from.clone();
            while segments.peek() == Some(&"super") {
                segments.next();
                base.pop();
            }
            base
        }
        // A child module by its bare name, from the file that declares it.
        child => {
            let mut key = from.clone();
            key.push(child.to_owned());
            if !modules.contains_key(&key) {
                return None;
            }
            from.clone()
        }
    };
    full.extend(segments.map(str::to_owned));
    (0..=full.len())
        .rev()
        .map(|k| full[..k].to_vec())
        .find(|m| modules.contains_key(m))
}

/// Each file's imports of other files: (target, through a re-export).
fn graph() -> BTreeMap<Module, BTreeSet<(Module, bool)>> {
    let modules = modules();
    let mut out = BTreeMap::new();
    for (module, path) in &modules {
        let text = std::fs::read_to_string(path).expect("read");
        let mut targets = BTreeSet::new();
        for (reexport, statement) in paths_in(&text, &children(&modules, module)) {
            for path in expand(&statement) {
                if let Some(target) = resolve(&modules, module, &path)
                    && &target != module
                {
                    targets.insert((target, reexport));
                }
            }
        }
        out.insert(module.clone(), targets);
    }
    out
}

fn name(m: &Module) -> String {
    if m.is_empty() {
        "lib".to_owned()
    } else {
        m.join("/")
    }
}

/// Every import of a file by one of a lower `rank` (`None`: unranked).
fn uphill(rank: impl Fn(&Module) -> Option<u8>) -> Vec<String> {
    let mut broken = Vec::new();
    for (from, targets) in graph() {
        for (to, _) in targets {
            if let (Some(a), Some(b)) = (rank(&from), rank(&to))
                && b > a
            {
                broken.push(format!("{} imports {}", name(&from), name(&to)));
            }
        }
    }
    broken
}

#[test]
fn the_layers_import_one_way() {
    let layer = |m: &Module| match m.first().map(String::as_str) {
        Some("physics") => Some(0),
        Some("hav") => Some(1),
        Some("draw") => Some(2),
        Some("app") => Some(3),
        _ => None,
    };
    let broken = uphill(layer);
    assert!(broken.is_empty(), "imports against the layers: {broken:#?}");
}

#[test]
fn the_drawing_stages_import_downhill() {
    // Scene building (scene/, figure/ and the shared number, font and
    // colour) needs no GPU and writes no file; the GPU renderer writes no
    // file either.
    let stage = |m: &Module| match (m.first().map(String::as_str), m.get(1).map(String::as_str)) {
        (Some("draw"), Some("render")) => Some(1),
        (Some("draw"), Some("vector" | "export")) => Some(2),
        (Some("draw"), Some(_)) => Some(0),
        _ => None,
    };
    let broken = uphill(stage);
    assert!(
        broken.is_empty(),
        "imports against the drawing stages: {broken:#?}"
    );
    // The stages are there to check.
    let graph = graph();
    for dir in ["scene", "figure", "render", "vector", "export"] {
        assert!(
            graph
                .keys()
                .any(|m| m.len() > 1 && m[0] == "draw" && m[1] == dir),
            "no draw/{dir}"
        );
    }
}

#[test]
fn no_file_imports_itself_through_others() {
    let graph = graph();
    let edges: BTreeMap<&Module, Vec<&Module>> = graph
        .iter()
        .map(|(m, t)| {
            (
                m,
                t.iter().filter(|(_, re)| !re).map(|(to, _)| to).collect(),
            )
        })
        .collect();
    // Depth-first search with colours: grey on the stack, black done.
    let mut colour: BTreeMap<&Module, u8> = BTreeMap::new();
    let mut cycles = Vec::new();
    fn visit<'a>(
        m: &'a Module,
        edges: &BTreeMap<&'a Module, Vec<&'a Module>>,
        colour: &mut BTreeMap<&'a Module, u8>,
        stack: &mut Vec<&'a Module>,
        cycles: &mut Vec<String>,
    ) {
        colour.insert(m, 1);
        stack.push(m);
        for &next in edges.get(m).into_iter().flatten() {
            match colour.get(next) {
                Some(1) => {
                    let at = stack.iter().position(|s| *s == next).unwrap_or(0);
                    let mut names: Vec<String> = stack[at..].iter().map(|s| name(s)).collect();
                    names.push(name(next));
                    cycles.push(names.join(" -> "));
                }
                Some(_) => {}
                None => visit(next, edges, colour, stack, cycles),
            }
        }
        stack.pop();
        colour.insert(m, 2);
    }
    for m in graph.keys() {
        if !colour.contains_key(m) {
            visit(m, &edges, &mut colour, &mut Vec::new(), &mut cycles);
        }
    }
    assert!(cycles.is_empty(), "import cycles: {cycles:#?}");
}

#[test]
fn the_checker_sees_imports_it_must_refuse() {
    // The parser and resolver on known text, so the two tests above cannot
    // pass by seeing nothing.
    let text = "use crate::physics::{fit, network::{linear::Linear, Network}};\n\
                pub use super::colour::Rgba;\n// use crate::app::x;\nfn f() {}\n\
                #[cfg(test)]\nmod tests {\n    use crate::app::state;\n}\n";
    let found = paths(text);
    assert_eq!(
        found,
        [
            (
                false,
                "crate::physics::{fit,network::{linear::Linear,Network}}".to_owned()
            ),
            (true, "super::colour::Rgba".to_owned())
        ]
    );
    assert_eq!(
        expand(&found[0].1),
        [
            "crate::physics::fit",
            "crate::physics::network::linear::Linear",
            "crate::physics::network::Network"
        ]
    );
    let modules = modules();
    let from: Module = vec!["draw".into(), "render".into(), "prepare".into()];
    assert_eq!(
        resolve(&modules, &from, "super::pipelines::Renderer"),
        Some(vec!["draw".into(), "render".into(), "pipelines".into()])
    );
    assert_eq!(
        resolve(&modules, &from, "crate::physics::network::linear::Linear"),
        Some(vec!["physics".into(), "network".into(), "linear".into()])
    );
    // The real graph holds the edges the layers allow.
    let graph = graph();
    let fit: Module = vec!["physics".into(), "fit".into()];
    assert!(
        graph[&fit]
            .iter()
            .any(|(to, _)| to.first().map(String::as_str) == Some("physics"))
    );
    let app_state: Module = vec!["app".into(), "state".into()];
    assert!(graph.contains_key(&app_state));
}

#[test]
fn the_checker_sees_paths_in_code() {
    // Inline paths count, whatever they start at; comments, strings,
    // characters and test modules do not.
    let text = r##"//! See [`crate::app::window`].
/// Calls `super::hidden::x()`.
pub(super) fn show(ui: &mut Ui) {
    if cond {
        return super::hav::show(ui);
    }
    let gpu = crate::draw::render::Gpu::new();
    let up = super::super::physics::model::Model::new(p);
    let s = "crate::app::state::quoted \" super::escaped::x";
    let r = r#"super::raw::x " crate::still_raw"#;
    let b = b"self::bytes";
    let (c, q, l): (char, u8, &'static str) = ('"', b'\'', "x"); // handarm::comment
    /* block crate::a /* nested super::b */ still crate::c */
    handarm::physics::fit
        ::fit(&x);
    self::inner::go();
    x.self_check();
    Self::new();
    pub(super) use super::colour::Rgba;
}
#[cfg(test)]
mod tests {
    fn t() {
        super::net_plots::show(ui);
        crate::app::state::X;
    }
}
fn after() -> crate::physics::params::Params {}
"##;
    let found = paths(text);
    let want = [
        (false, "super::hav::show"),
        (false, "crate::draw::render::Gpu::new"),
        (false, "super::super::physics::model::Model::new"),
        (false, "handarm::physics::fit::fit"),
        (false, "self::inner::go"),
        (true, "super::colour::Rgba"),
        (false, "crate::physics::params::Params"),
    ];
    assert_eq!(
        found,
        want.map(|(re, p)| (re, p.to_owned())),
        "in:\n{}",
        code(text)
    );
    // Resolved from the file that would hold it.
    let modules = modules();
    let from: Module = vec!["app".into(), "plots".into()];
    let resolved: Vec<Option<Module>> = found
        .iter()
        .map(|(_, p)| resolve(&modules, &from, p))
        .collect();
    let m = |s: &str| Some(s.split('/').map(str::to_owned).collect::<Module>());
    assert_eq!(
        resolved,
        [
            m("app/hav"),
            m("draw/render"),
            m("physics/model"),
            m("physics/fit"),
            m("app/plots"),
            m("app"),
            m("physics/params"),
        ]
    );
    // A child module's bare name, from the file that declares it (and only
    // there): `fast::damped_roots` in `modal.rs`.
    let modal: Module = vec!["physics".into(), "modal".into()];
    let bare = paths_in(
        "fn f() { fast::damped_roots(&c, 0); }",
        &children(&modules, &modal),
    );
    assert_eq!(bare, [(false, "fast::damped_roots".to_owned())]);
    assert_eq!(
        resolve(&modules, &modal, &bare[0].1),
        m("physics/modal/fast")
    );
    assert_eq!(resolve(&modules, &from, "fast::damped_roots"), None);
    // The real graph: the explorer's state names its panels' inputs
    // inline (`super::analyses::ExposureInputs`), `handarm-headless` is in
    // it with its own `crate::`, and a `#[path]` file is the module that
    // names it.
    let graph = graph();
    assert!(
        graph[&vec!["app".to_owned(), "state".to_owned()]]
            .contains(&(vec!["app".to_owned(), "analyses".to_owned()], false))
    );
    let network: Module = vec![HEADLESS.to_owned(), "network".into()];
    assert!(
        graph[&network]
            .iter()
            .any(|(to, _)| to.first().is_some_and(|m| m == "physics"))
    );
    assert!(
        graph[&network]
            .iter()
            .any(|(to, _)| to.first().is_some_and(|m| m == HEADLESS))
    );
    assert!(graph.contains_key(&vec![
        "app".to_owned(),
        "canvas".to_owned(),
        "tests".to_owned()
    ]));
}

/// The explorer's files in the order ARCHITECTURE.md gives them ("Imports
/// run one way: `window` → `canvas`, `frame_log`, `export` → `ui` → …"):
/// a file imports only files of its own rank or lower. `state/`'s parts
/// rank with `state`; `cli`, `view`, `fonts`, `mod.rs` and the test files
/// are not in the order.
fn app_rank(m: &Module) -> Option<u8> {
    if m.first().map(String::as_str) != Some("app") {
        return None;
    }
    Some(match m.get(1).map(String::as_str)? {
        "window" => 7,
        "canvas" | "frame_log" | "export" if m.len() == 2 => 6,
        "ui" => 5,
        "plots" | "plot_common" | "hav" | "fit_panel" | "glove_panel" => 4,
        "state" => 3,
        "session" => 2,
        "shared" | "analyses" | "calibration" => 1,
        "worker" => 0,
        _ => return None,
    })
}

#[test]
fn the_app_imports_in_its_stated_order() {
    let broken = uphill(app_rank);
    assert!(
        broken.is_empty(),
        "imports against src/app/'s order (ARCHITECTURE.md): {broken:#?}"
    );
    // Every ranked name is a file, and the order has edges to hold.
    let graph = graph();
    for name in [
        "window",
        "canvas",
        "frame_log",
        "export",
        "ui",
        "plots",
        "plot_common",
        "hav",
        "fit_panel",
        "glove_panel",
        "state",
        "session",
        "shared",
        "analyses",
        "calibration",
        "worker",
    ] {
        let m: Module = vec!["app".into(), name.into()];
        assert!(graph.contains_key(&m), "no src/app/{name}.rs");
        assert!(app_rank(&m).is_some());
    }
    let ranked_edges = graph
        .iter()
        .flat_map(|(from, to)| to.iter().map(move |(to, _)| (from, to)))
        .filter(|(a, b)| app_rank(a).is_some() && app_rank(b).is_some())
        .count();
    assert!(ranked_edges > 20, "{ranked_edges} edges in src/app");
}

/// The renderer draws a scene: it imports nothing of the physics and
/// nothing of the explorer (ARCHITECTURE.md, "One renderer per device,
/// many targets"; its crates are checked with the library's).
#[test]
fn the_renderer_knows_no_physics_and_no_app() {
    let mut broken = Vec::new();
    let mut seen = 0;
    for (from, targets) in graph() {
        if from.len() < 2 || from[0] != "draw" || from[1] != "render" {
            continue;
        }
        for (to, _) in targets {
            seen += 1;
            if matches!(
                to.first().map(String::as_str),
                Some("physics" | "hav" | "app")
            ) {
                broken.push(format!("{} imports {}", name(&from), name(&to)));
            }
        }
    }
    assert!(broken.is_empty(), "the renderer imports: {broken:#?}");
    assert!(seen > 5, "draw/render imports {seen} files");
}

/// The crates a file names: the first segment of each of its paths
/// (`use` statements and paths in code), among `deps`.
fn crates_named(text: &str, deps: &BTreeSet<String>) -> BTreeSet<String> {
    paths_from(text, |_| true)
        .iter()
        .flat_map(|(_, p)| expand(p))
        .filter_map(|p| {
            let first = p.trim_start_matches("::").split("::").next()?.to_owned();
            deps.contains(&first).then_some(first)
        })
        .collect()
}

/// The names (as paths write them: `-` as `_`) of the packages a
/// manifest's `[dependencies]` lists.
fn dependencies(manifest: &str) -> BTreeSet<String> {
    let text = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join(manifest))
        .expect("manifest");
    text.lines()
        .skip_while(|l| l.trim() != "[dependencies]")
        .skip(1)
        .take_while(|l| !l.starts_with('['))
        .filter_map(|l| {
            let (name, _) = l.split_once('=')?;
            let name = name.trim().split('.').next()?.trim();
            (!name.is_empty() && !name.starts_with('#')).then(|| name.replace('-', "_"))
        })
        .collect()
}

/// What `src/physics/` and `src/hav/` may depend on (ARCHITECTURE.md,
/// "Physics never imports wgpu, egui or winit").
const PHYSICS_CRATES: [&str; 8] = [
    "nalgebra",
    "num_complex",
    "twofloat",
    "rayon",
    "toml",
    "csv",
    "serde",
    "thiserror",
];

/// What `src/draw/` adds.
const DRAW_CRATES: [&str; 8] = [
    "wgpu", "glam", "ab_glyph", "image", "gif", "svg2pdf", "bytemuck", "pollster",
];

/// The window and UI crates, which only `src/app/` names.
const WINDOW_CRATES: [&str; 5] = ["winit", "egui", "egui_winit", "egui_wgpu", "egui_plot"];

#[test]
fn each_layer_names_only_its_crates() {
    let deps = dependencies("Cargo.toml");
    let headless_deps = dependencies("headless/Cargo.toml");
    for c in PHYSICS_CRATES
        .iter()
        .chain(&DRAW_CRATES)
        .chain(&WINDOW_CRATES)
    {
        assert!(deps.contains(*c), "{c} is not a dependency");
    }
    let mut broken = Vec::new();
    let mut seen = BTreeSet::new();
    for (module, path) in modules() {
        let text = std::fs::read_to_string(&path).expect("read");
        let (allowed, deps): (Vec<&str>, &BTreeSet<String>) =
            match module.first().map(String::as_str) {
                Some("app") => continue,
                Some("physics" | "hav") => (PHYSICS_CRATES.to_vec(), &deps),
                Some(HEADLESS) => {
                    // Whatever its own manifest gives it, and no window.
                    let mine: Vec<&str> = headless_deps.iter().map(String::as_str).collect();
                    let all: BTreeSet<String> = deps.union(&headless_deps).cloned().collect();
                    for c in crates_named(&text, &all) {
                        if WINDOW_CRATES.contains(&c.as_str()) || !mine.contains(&c.as_str()) {
                            broken.push(format!("{} names {c}", name(&module)));
                        }
                    }
                    continue;
                }
                // draw/, and the library's root files.
                _ => ([PHYSICS_CRATES, DRAW_CRATES].concat(), &deps),
            };
        for c in crates_named(&text, deps) {
            if !allowed.contains(&c.as_str()) {
                broken.push(format!("{} names {c}", name(&module)));
            }
            seen.insert((module.first().cloned().unwrap_or_default(), c));
        }
    }
    assert!(
        broken.is_empty(),
        "crates outside a layer's list (ARCHITECTURE.md): {broken:#?}"
    );
    // The scan sees the crates it must.
    for (layer, c) in [("physics", "nalgebra"), ("hav", "serde"), ("draw", "wgpu")] {
        assert!(
            seen.contains(&(layer.to_owned(), c.to_owned())),
            "{layer} names no {c}"
        );
    }
}

#[test]
fn handarm_headless_is_built_without_the_gui() {
    // The window crates are optional, in the `gui` feature; the workspace's
    // `handarm` (the one `handarm-headless` takes) has default features off.
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let manifest = std::fs::read_to_string(root.join("Cargo.toml")).expect("Cargo.toml");
    let gui = manifest
        .lines()
        .find(|l| l.starts_with("gui = ["))
        .expect("a gui feature");
    for c in WINDOW_CRATES {
        let package = if c == "egui_plot" {
            c.to_owned()
        } else {
            c.replace('_', "-")
        };
        assert!(
            gui.contains(&format!("\"dep:{package}\"")),
            "{package} is not in {gui}"
        );
        let line = manifest
            .lines()
            .find(|l| l.starts_with(&format!("{package} = ")))
            .unwrap_or_else(|| panic!("no dependency {package}"));
        assert!(line.contains("optional = true"), "{line}");
    }
    let workspace = manifest
        .lines()
        .find(|l| l.starts_with("handarm = { path = \".\""))
        .expect("the workspace's handarm");
    assert!(
        workspace.contains("default-features = false"),
        "{workspace}"
    );
    let headless = std::fs::read_to_string(root.join("headless/Cargo.toml")).expect("manifest");
    assert!(
        headless
            .lines()
            .any(|l| l.trim() == "handarm.workspace = true"),
        "handarm-headless takes another handarm"
    );
    // And the library does not hold the explorer.
    let lib = code(&std::fs::read_to_string(root.join("src/lib.rs")).expect("lib.rs"));
    assert!(
        !lib.split_whitespace()
            .collect::<Vec<_>>()
            .windows(2)
            .any(|w| w[0] == "mod" && w[1].trim_end_matches(';') == "app"),
        "src/lib.rs declares the app"
    );
}

/// The words of `text`'s code (outside comments, literals and test
/// modules).
fn words(text: &str) -> BTreeSet<String> {
    code(text)
        .split(|c: char| !(c.is_alphanumeric() || c == '_'))
        .filter(|w| !w.is_empty())
        .map(str::to_owned)
        .collect()
}

/// Every source file of `src/` and `headless/src/`: (path from the root,
/// text).
fn sources() -> Vec<(String, String)> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut files = Vec::new();
    walk(&root.join("src"), &mut files);
    walk(&root.join("headless/src"), &mut files);
    files
        .into_iter()
        .map(|path| {
            let rel = path.strip_prefix(root).expect("below the root");
            let rel = rel.to_string_lossy().replace('\\', "/");
            (rel, std::fs::read_to_string(&path).expect("read"))
        })
        .collect()
}

/// Every source file of the library (`src/` but `src/app/` and
/// `src/main.rs`) and of `handarm-headless`: (path from the root, text).
fn non_app_sources() -> Vec<(String, String)> {
    (sources().into_iter())
        .filter(|(rel, _)| !rel.starts_with("src/app/") && rel != "src/main.rs")
        .collect()
}

#[test]
fn only_the_app_reads_a_clock() {
    // ARCHITECTURE.md: "Only the app reads a clock", "Nothing reads a
    // clock": time is an argument everywhere in the library, and in
    // `handarm-headless`.
    const CLOCKS: [&str; 3] = ["Instant", "SystemTime", "UNIX_EPOCH"];
    let mut found = Vec::new();
    for (rel, text) in non_app_sources() {
        let words = words(&text);
        for clock in CLOCKS {
            if words.contains(clock) {
                found.push(format!("{rel}: {clock}"));
            }
        }
    }
    assert!(found.is_empty(), "clocks read outside src/app: {found:#?}");
    // The scan sees a clock where there is one.
    assert!(words("let t = std::time::Instant::now();").contains("Instant"));
    assert!(!words("// Instant::now()\nlet s = \"SystemTime\";").contains("Instant"));
}

#[test]
fn no_hash_map_reaches_output() {
    // ARCHITECTURE.md, "Deterministic output": no HashMap is iterated
    // into output. Each hashed collection is listed with why it cannot be.
    const LOOKED_UP_ONLY: [(&str, &str); 1] = [(
        "src/draw/render/text.rs",
        "the glyph cache: looked up and cleared, never iterated",
    )];
    let mut found = Vec::new();
    for (rel, text) in non_app_sources() {
        let words = words(&text);
        if !(words.contains("HashMap") || words.contains("HashSet")) {
            continue;
        }
        match LOOKED_UP_ONLY.iter().find(|(file, _)| *file == rel) {
            Some(_) => {
                let code = code(&text);
                for iterated in [
                    ".iter()",
                    ".keys()",
                    ".values()",
                    ".drain()",
                    ".into_iter()",
                    "in &self.",
                ] {
                    if code.contains(&format!("cache{iterated}"))
                        || (iterated == "in &self." && code.contains("in &self.cache"))
                    {
                        found.push(format!("{rel}: iterates its cache ({iterated})"));
                    }
                }
            }
            None => found.push(rel),
        }
    }
    assert!(
        found.is_empty(),
        "hashed collections (use a BTreeMap, or say why it is never iterated): {found:#?}"
    );
}

#[test]
fn gpu_tests_fail_in_ci_rather_than_skip() {
    // ARCHITECTURE.md, "GPU tests never pass silently": every file that
    // skips a test without an adapter (printing SKIPPED) fails it instead
    // when `CI` is set.
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut files = Vec::new();
    for dir in ["src", "tests", "headless/src", "headless/tests", "benches"] {
        walk(&root.join(dir), &mut files);
    }
    let mut skipping = 0;
    let mut silent = Vec::new();
    for path in files {
        let text = std::fs::read_to_string(&path).expect("read");
        // (This file names the word to look for.)
        if path.ends_with("tests/architecture.rs") || !text.contains("\"SKIPPED") {
            continue;
        }
        skipping += 1;
        if !text.contains("var_os(\"CI\")") {
            silent.push(path.display().to_string());
        }
    }
    assert!(silent.is_empty(), "skip without a CI check: {silent:#?}");
    assert!(skipping >= 4, "{skipping} files skip GPU tests");
}

#[test]
fn files_are_written_atomically() {
    // ARCHITECTURE.md, "Exports are atomic": every file is written through
    // `draw::export::files` (a temporary renamed when complete).
    const WRITERS: [&str; 5] = [
        "fs::write",
        "File::create",
        "OpenOptions",
        "fs::create_dir",
        "fs::rename",
    ];
    let mut found = Vec::new();
    for (rel, text) in sources() {
        if rel == "src/draw/export/files.rs" || rel.ends_with("tests.rs") {
            continue;
        }
        let code: String = code(&text).chars().filter(|c| !c.is_whitespace()).collect();
        for w in WRITERS {
            // A word of its own: `AtomicFile::create` is the way in.
            if code
                .match_indices(w)
                .any(|(i, _)| !code[..i].ends_with(|c: char| c.is_alphanumeric() || c == '_'))
            {
                found.push(format!("{rel}: {w}"));
            }
        }
    }
    assert!(
        found.is_empty(),
        "files written past draw::export::files: {found:#?}"
    );
}

/// The longest a function may run, in lines from `fn` to its closing brace.
const MAX_FUNCTION_LINES: usize = 120;

/// Each function of `text` longer than `limit`: (name, first line, lines).
/// A function is a line `[pub…] [const] fn NAME` and runs to the first
/// line after it that is its own indentation and a lone `}` (rustfmt's
/// layout, which `.ci/run` enforces).
fn long_functions(text: &str, limit: usize) -> Vec<(String, usize, usize)> {
    let lines: Vec<&str> = text.lines().collect();
    let mut out = Vec::new();
    for (i, line) in lines.iter().enumerate() {
        let indent = line.len() - line.trim_start().len();
        let mut rest = line.trim_start();
        if let Some(r) = rest.strip_prefix("pub") {
            rest = r
                .trim_start_matches(|c: char| c != ' ' && c != '(')
                .trim_start();
            if rest.starts_with('(') {
                rest = rest.split_once(')').map_or("", |(_, r)| r).trim_start();
            }
        }
        rest = rest.strip_prefix("const ").unwrap_or(rest);
        let Some(sig) = rest.strip_prefix("fn ") else {
            continue;
        };
        let name: String = sig
            .chars()
            .take_while(|c| c.is_alphanumeric() || *c == '_')
            .collect();
        // A declaration without a body (a trait's) ends at `;`.
        let close = " ".repeat(indent) + "}";
        let end = lines[i..].iter().position(|l| {
            *l == close || (l.trim_end().ends_with(';') && !l.contains('{') && *l == lines[i])
        });
        if let Some(n) = end
            && n + 1 > limit
        {
            out.push((name, i + 1, n + 1));
        }
    }
    out
}

#[test]
fn no_function_runs_over_120_lines() {
    let mut long = Vec::new();
    for (rel, text) in sources() {
        for (name, line, n) in long_functions(&text, MAX_FUNCTION_LINES) {
            long.push(format!("{rel}:{line}: {name}, {n} lines"));
        }
    }
    assert!(
        long.is_empty(),
        "functions over {MAX_FUNCTION_LINES} lines: {long:#?}"
    );
    // The measure itself, on a known text.
    let body = (0..130).map(|_| "    x();\n").collect::<String>();
    let text = format!("pub(crate) fn big() {{\n{body}}}\nfn small() {{\n}}\n");
    assert_eq!(
        long_functions(&text, MAX_FUNCTION_LINES),
        [("big".to_owned(), 1, 132)]
    );
}

/// The format specs of `line` that fix a precision (`{:.3}`, `{v:>9.2e}`,
/// `{:.prec$}`, `{:.*}`): numbers written past [`handarm::draw::number`].
fn precision_specs(line: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut rest = line;
    while let Some(open) = rest.find('{') {
        rest = &rest[open + 1..];
        let Some(close) = rest.find(['}', '{']) else {
            break;
        };
        let inside = &rest[..close];
        if let Some((arg, spec)) = inside.split_once(':')
            && arg
                .chars()
                .all(|c| c.is_alphanumeric() || c == '_' || c == '.')
            && let Some((_, precision)) = spec.split_once('.')
            && !precision.is_empty()
            && precision
                .trim_end_matches(['e', 'E', '?'])
                .chars()
                .all(|c| c.is_alphanumeric() || c == '_' || c == '$' || c == '*')
            && !spec.contains(' ')
        {
            out.push(format!("{{{inside}}}"));
        }
        rest = &rest[close..];
    }
    out
}

/// The lines of `text` outside its tests: up to a `#[cfg(test)]` at the
/// top level.
fn outside_tests(text: &str) -> impl Iterator<Item = (usize, &str)> {
    text.lines()
        .enumerate()
        .take_while(|(_, l)| *l != "#[cfg(test)]")
}

#[test]
fn numbers_are_printed_through_one_formatter() {
    // Rounding, not display: the sweep's grid rounds a value to 15 digits
    // by its text.
    const EXEMPT: [(&str, &str); 1] = [("src/physics/sweep.rs", "{x:.14e}")];
    let mut found = Vec::new();
    for (rel, text) in sources() {
        if rel == "src/draw/number.rs" || rel.ends_with("tests.rs") {
            continue;
        }
        for (i, line) in outside_tests(&text) {
            for spec in precision_specs(line) {
                if !EXEMPT.contains(&(rel.as_str(), spec.as_str())) {
                    found.push(format!("{rel}:{}: {spec}", i + 1));
                }
            }
        }
    }
    assert!(
        found.is_empty(),
        "numbers formatted past draw::number (use fixed, places, sig, sci or cell): {found:#?}"
    );
    // The scanner itself, on known lines.
    assert_eq!(
        precision_specs(r#"format!("{name} {v:>9.2} and {:.3e} {x:.prec$}, {:.*}", 1)"#),
        ["{v:>9.2}", "{:.3e}", "{x:.prec$}", "{:.*}"]
    );
    assert!(precision_specs(r#"format!("{name:>8} {:>w$} {0:?} {}", a)"#).is_empty());
}

/// Where a wgpu descriptor in `text` (its code, comments and strings
/// blanked) gives no label: (line, what). `InstanceDescriptor` has no
/// label field.
fn unlabelled(text: &str) -> Vec<(usize, String)> {
    let code = code(text);
    let line = |i: usize| code[..i].matches('\n').count() + 1;
    let mut found = Vec::new();
    for (i, _) in code.match_indices("wgpu::") {
        // wgpu's own, not `egui_wgpu::ScreenDescriptor`.
        if code[..i].ends_with(|c: char| c.is_alphanumeric() || c == '_') {
            continue;
        }
        // The path's last segment (`wgpu::util::BufferInitDescriptor`).
        let rest = &code[i + 6..];
        let mut path: String = (rest.chars())
            .take_while(|c| c.is_alphanumeric() || *c == ':' || *c == '_')
            .collect();
        if path.ends_with("::default") {
            path.truncate(path.len() - "::default".len());
        }
        let name = path.rsplit("::").next().unwrap_or_default().to_owned();
        let after = rest[path.len()..].trim_start();
        if !name.ends_with("Descriptor") || name == "InstanceDescriptor" {
            continue;
        }
        if after.starts_with("::default()") {
            found.push((line(i), format!("{name}::default()")));
        } else if after.starts_with('{') {
            let (mut depth, mut end) = (0, after.len());
            for (k, c) in after.char_indices() {
                depth += i32::from(c == '{') - i32::from(c == '}');
                if depth == 0 {
                    end = k;
                    break;
                }
            }
            if !after[..end].contains("label: Some") {
                found.push((line(i), name));
            }
        }
    }
    for (i, _) in code.match_indices("create_view(&Default::default())") {
        found.push((line(i), "a view by Default::default()".to_owned()));
    }
    found.sort();
    found
}

#[test]
fn every_wgpu_object_has_a_label() {
    // ARCHITECTURE.md, "GPU structs mirror WGSL …; every wgpu object has
    // a label".
    let mut found = Vec::new();
    for (rel, text) in sources() {
        if rel.ends_with("tests.rs") {
            continue;
        }
        for (line, what) in unlabelled(&text) {
            found.push(format!("{rel}:{line}: {what}"));
        }
    }
    assert!(found.is_empty(), "wgpu objects without a label: {found:#?}");
    // The scanner, on known text.
    let text = "let a = d.create_texture(&wgpu::TextureDescriptor { label: Some(\"t\"), size });\n\
                let b = t.create_view(&wgpu::TextureViewDescriptor::default());\n\
                let c = d.create_sampler(&wgpu::SamplerDescriptor { mag_filter: f, ..Default::default() });\n\
                let e = t.create_view(&Default::default());\n\
                let i = wgpu::Instance::new(&wgpu::InstanceDescriptor { backends });\n\
                let s = egui_wgpu::ScreenDescriptor { size_in_pixels };\n\
                let u = d.create_buffer_init(&wgpu::util::BufferInitDescriptor { contents });\n\
                let n = d.create_buffer(&wgpu::BufferDescriptor { label: None, size });\n";
    let lines: Vec<usize> = unlabelled(text).into_iter().map(|(l, _)| l).collect();
    assert_eq!(lines, [2, 3, 4, 7, 8]);
}
