//! The spec layer imports nothing above it: every module under `src/scenario/` may name only
//! the leaves and the model-family types it deserialises into, by `use` or by an inline
//! `crate::...` path. A new upward import fails here with the file, line and module.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)] // test code may fail loudly

mod common;

use std::path::{Path, PathBuf};

/// What `src/scenario/` may import: itself and the leaves.
const ALLOWED: [&str; 7] = [
    "scenario", "channel", "config", "error", "shape", "bounded", "Result",
];

/// And, of the identification code, only the model-family enums its files deserialise into
/// (never the estimators, their options or search spaces: building those is `ident`'s).
const ALLOWED_ITEMS: [&str; 2] = ["ident::Structure", "ident::search::Selection"];

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).expect("src/scenario is readable") {
        let path = entry.expect("a directory entry").path();
        if path.is_dir() {
            rust_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

/// The code of a line without its `//` comment and string literals (roughly: enough for
/// paths, which never sit inside strings in this crate's spec layer).
fn code_of(line: &str) -> String {
    let mut out = String::new();
    let mut in_string = false;
    let mut chars = line.chars().peekable();
    while let Some(c) = chars.next() {
        match c {
            '"' => in_string = !in_string,
            '\\' if in_string => {
                chars.next();
            }
            '/' if !in_string && chars.peek() == Some(&'/') => break,
            _ if !in_string => out.push(c),
            _ => {}
        }
    }
    out
}

/// The top-level modules a file names through `crate::`, with the line of each, including
/// the members of grouped imports such as `use crate::{data::Dataset, sim}`.
fn crate_imports(text: &str) -> Vec<(usize, String)> {
    let mut found = Vec::new();
    let mut group: Option<usize> = None;
    for (i, line) in text.lines().enumerate() {
        let code = code_of(line);
        let mut rest = code.as_str();
        if let Some(line_no) = group {
            // Inside `use crate::{ ... }` spanning lines: each item's first segment.
            for item in rest.split(',') {
                let head = item.trim().trim_start_matches('{').trim();
                let name: String = head
                    .chars()
                    .take_while(|c| c.is_alphanumeric() || *c == '_')
                    .collect();
                if !name.is_empty() {
                    found.push((line_no.max(i + 1), name));
                }
            }
            if rest.contains('}') {
                group = None;
            }
            continue;
        }
        while let Some(at) = rest.find("crate::") {
            let after = &rest[at + "crate::".len()..];
            if let Some(inner) = after.strip_prefix('{') {
                let close = inner.find('}');
                let body = close.map_or(inner, |c| &inner[..c]);
                for item in body.split(',') {
                    let name: String = item
                        .trim()
                        .chars()
                        .take_while(|c| c.is_alphanumeric() || *c == '_')
                        .collect();
                    if !name.is_empty() {
                        found.push((i + 1, name));
                    }
                }
                if close.is_none() {
                    group = Some(i + 1);
                }
            } else {
                let path: String = after
                    .chars()
                    .take_while(|c| c.is_alphanumeric() || *c == '_' || *c == ':')
                    .collect();
                found.push((i + 1, path.trim_end_matches(':').to_string()));
            }
            rest = after;
        }
    }
    found
}

fn upward_imports(root: &Path) -> Vec<String> {
    let mut files = Vec::new();
    rust_files(&root.join("src/scenario"), &mut files);
    files.sort();
    let mut bad = Vec::new();
    for f in &files {
        let text = std::fs::read_to_string(f).expect("a source file is readable");
        for (line, module) in crate_imports(&text) {
            let top = module.split("::").next().unwrap_or("");
            if !ALLOWED.contains(&top) && !ALLOWED_ITEMS.contains(&module.as_str()) {
                bad.push(format!(
                    "{}:{line}: imports `crate::{module}`",
                    f.strip_prefix(root).unwrap_or(f).display()
                ));
            }
        }
    }
    bad
}

#[test]
fn the_spec_layer_imports_nothing_above_it() {
    let bad = upward_imports(&common::root());
    assert!(
        bad.is_empty(),
        "src/scenario/ must not import the runtime (it may name {ALLOWED:?} and {ALLOWED_ITEMS:?}):\n{}",
        bad.join("\n")
    );
}

#[test]
fn the_check_sees_every_form_of_import() {
    let text = "use crate::config::Check;\n\
                use crate::{error::Result, data::Dataset};\n\
                use crate::{\n    channel::Unit,\n    sim::ArmPlant,\n};\n\
                fn f() { let k = crate::control::SignalKind::Gain; } // crate::record in a comment\n\
                const S: &str = \"crate::report in a string\";\n";
    let names: Vec<String> = crate_imports(text).into_iter().map(|(_, m)| m).collect();
    assert_eq!(
        names,
        [
            "config::Check",
            "error",
            "data",
            "channel",
            "sim",
            "control::SignalKind::Gain"
        ]
    );
}
