//! ARCHITECTURE.md's invariants on imports, checked on the source:
//!
//! - the layers run one way: `physics` imports neither `hav`, `draw` nor
//!   `app`; `hav` imports neither `draw` nor `app`; `draw` imports no
//!   `app`;
//! - the drawing stages import downhill: scene building (`draw/scene/`,
//!   `draw/figure/`, `number`, `font`, `colour`) imports no GPU, vector
//!   or file stage, and the GPU stage (`draw/render/`) none of the latter;
//! - no file-level import cycle: the graph of `use` statements between the
//!   files of `src/` (a `pub use` re-export is a facade, not a dependency,
//!   and is left out; so is each file's `#[cfg(test)] mod tests`) has no
//!   cycle.
//!
//! And the rules beside them: no function over 120 lines, and no format
//! string that fixes a precision past `draw::number`.
//!
//! A `use` path is resolved to the deepest file module it names
//! (`crate::physics::network::linear::NetLinear` → `physics/network/linear.rs`),
//! `super::` and `self::` from the importing file's module.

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

/// Every file module of `src/` (the library; `main.rs` is the binary).
fn modules() -> BTreeMap<Module, PathBuf> {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    walk(&src, &mut files);
    let mut out = BTreeMap::new();
    for path in files {
        let rel = path
            .strip_prefix(&src)
            .expect("under src")
            .with_extension("");
        let mut module: Module = rel
            .components()
            .map(|c| c.as_os_str().to_string_lossy().into_owned())
            .collect();
        match module.last().map(String::as_str) {
            Some("mod") => {
                module.pop();
            }
            Some("lib") if module.len() == 1 => module.clear(),
            Some("main") if module.len() == 1 => continue,
            _ => {}
        }
        out.insert(module, path);
    }
    out
}

/// The `use` statements of `text` before its test module: (re-export,
/// path without spaces).
fn uses(text: &str) -> Vec<(bool, String)> {
    let body = text
        .find("#[cfg(test)]\nmod tests")
        .map_or(text, |i| &text[..i]);
    let mut out = Vec::new();
    let mut lines = body.lines();
    while let Some(line) = lines.next() {
        let line = line.trim_start();
        // `use …`, `pub use …`, `pub(crate) use …`: a statement at the
        // start of its line (not a word in a comment).
        let (reexport, rest) = if let Some(r) = line.strip_prefix("use ") {
            (false, r)
        } else if let Some(r) = line
            .strip_prefix("pub ")
            .or_else(|| line.strip_prefix("pub(crate) "))
            .or_else(|| line.strip_prefix("pub(super) "))
            .and_then(|r| r.strip_prefix("use "))
        {
            (true, r)
        } else {
            continue;
        };
        let mut statement = rest.to_owned();
        while !statement.contains(';') {
            match lines.next() {
                Some(more) => statement.push_str(more),
                None => break,
            }
        }
        let path: String = statement
            .split(';')
            .next()
            .unwrap_or("")
            .chars()
            .filter(|c| !c.is_whitespace())
            .collect();
        out.push((reexport, path));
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
        "crate" => {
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
        _ => return None,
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
        for (reexport, statement) in uses(&text) {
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
    let text = "use crate::physics::{fit, network::{linear::NetLinear, Network}};\n\
                pub use super::colour::Rgba;\n// use crate::app::x;\nfn f() {}\n\
                #[cfg(test)]\nmod tests {\n    use crate::app::state;\n}\n";
    let found = uses(text);
    assert_eq!(
        found,
        [
            (
                false,
                "crate::physics::{fit,network::{linear::NetLinear,Network}}".to_owned()
            ),
            (true, "super::colour::Rgba".to_owned())
        ]
    );
    assert_eq!(
        expand(&found[0].1),
        [
            "crate::physics::fit",
            "crate::physics::network::linear::NetLinear",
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
        resolve(
            &modules,
            &from,
            "crate::physics::network::linear::NetLinear"
        ),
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
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut files = Vec::new();
    walk(&root.join("src"), &mut files);
    walk(&root.join("headless/src"), &mut files);
    let mut long = Vec::new();
    for path in files {
        let text = std::fs::read_to_string(&path).expect("read");
        for (name, line, n) in long_functions(&text, MAX_FUNCTION_LINES) {
            long.push(format!("{}:{line}: {name}, {n} lines", path.display()));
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
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut files = Vec::new();
    walk(&root.join("src"), &mut files);
    walk(&root.join("headless/src"), &mut files);
    let mut found = Vec::new();
    for path in files {
        let rel = path.strip_prefix(root).expect("below the root");
        let rel = rel.to_string_lossy().replace('\\', "/");
        if rel == "src/draw/number.rs" || rel.ends_with("tests.rs") {
            continue;
        }
        let text = std::fs::read_to_string(&path).expect("read");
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
