//! The library's layers only point down (docs/architecture.md): a module may use modules of a
//! lower layer, never one of its own layer or above. Read from the sources, so a new upward
//! `use` fails here before it is reviewed.

use std::collections::BTreeSet;
use std::path::Path;

/// Lowest first. Modules on one line are siblings and must not use each other.
const LAYERS: &[&[&str]] = &[
    &["versioned", "jsonl", "error"],
    &["scene", "exploration"],
    &["trajectory", "planning"],
    &["srg"],
    &["model"],
    &["decision"],
    &["navigator"],
    &["training", "evaluation", "ros"],
];

fn layer_of(module: &str) -> Option<usize> {
    LAYERS.iter().position(|layer| layer.contains(&module))
}

/// `(file, top-level module)` for every library source file (the binaries' `cli` is above all).
fn library_files() -> Vec<(std::path::PathBuf, String)> {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    let mut pending = vec![src.clone()];
    while let Some(dir) = pending.pop() {
        for entry in std::fs::read_dir(&dir).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                pending.push(path);
            } else if path.extension().is_some_and(|e| e == "rs") {
                let relative = path.strip_prefix(&src).unwrap();
                let first = relative.components().next().unwrap().as_os_str().to_string_lossy().trim_end_matches(".rs").to_owned();
                if !["lib", "main", "bin", "cli"].contains(&first.as_str()) {
                    files.push((path, first));
                }
            }
        }
    }
    files.sort();
    files
}

/// Modules named as `crate::<module>` in `text`, grouped ones (`crate::{a::X, b}`) too.
fn modules_used(text: &str) -> BTreeSet<String> {
    let mut used = BTreeSet::new();
    for (at, _) in text.match_indices("crate::") {
        let rest = &text[at + "crate::".len()..];
        match rest.strip_prefix('{') {
            Some(group) => used.extend(group_heads(group).into_iter().filter(|name| name != "self")),
            None => used.extend(leading_name(rest)),
        }
    }
    used
}

/// The identifier `text` starts with, if any.
fn leading_name(text: &str) -> Option<String> {
    let name: String = text.trim_start().chars().take_while(|c| c.is_ascii_alphanumeric() || *c == '_').collect();
    (!name.is_empty()).then_some(name)
}

/// The first name of each item of a `{...}` group whose opening brace `group` follows, up to
/// its matching closing brace.
fn group_heads(group: &str) -> Vec<String> {
    let (mut heads, mut depth, mut item_start) = (Vec::new(), 0usize, 0usize);
    for (i, c) in group.char_indices() {
        match c {
            '{' => depth += 1,
            '}' if depth == 0 => {
                heads.extend(leading_name(&group[item_start..i]));
                break;
            }
            '}' => depth -= 1,
            ',' if depth == 0 => {
                heads.extend(leading_name(&group[item_start..i]));
                item_start = i + 1;
            }
            _ => {}
        }
    }
    heads
}

#[test]
fn grouped_imports_name_each_module() {
    let used = modules_used("use crate::{scene::{Scene, Wall}, model::Model, self};\nlet x = crate::srg::Srg::new();");
    assert_eq!(used, ["model", "scene", "srg"].map(String::from).into_iter().collect::<BTreeSet<_>>());
    assert_eq!(modules_used("use crate::{\n    navigator::Mode,\n};"), ["navigator".to_string()].into_iter().collect());
}

#[test]
fn every_library_module_has_a_layer() {
    for (path, module) in library_files() {
        assert!(layer_of(&module).is_some(), "{} belongs to module `{module}`, which tests/layers.rs does not place", path.display());
    }
}

#[test]
fn library_modules_only_use_lower_layers() {
    let mut upward = Vec::new();
    for (path, module) in library_files() {
        let Some(own) = layer_of(&module) else { continue };
        let text = std::fs::read_to_string(&path).unwrap();
        for used in modules_used(&text) {
            if used == module {
                continue;
            }
            match layer_of(&used) {
                Some(layer) if layer < own => {}
                Some(_) => upward.push(format!("{} (`{module}`) uses `{used}`", path.display())),
                None => {}
            }
        }
    }
    assert!(upward.is_empty(), "uses at or above their own layer:\n{}", upward.join("\n"));
}

#[test]
fn the_check_sees_an_upward_use() {
    let used = modules_used("use crate::navigator::Navigator;\nlet x = crate::scene::planar_xy(a, b);");
    assert_eq!(used, BTreeSet::from(["navigator".to_owned(), "scene".to_owned()]));
    assert!(layer_of("navigator") > layer_of("scene"));
}
