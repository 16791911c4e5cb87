//! No function in `src/` (unit-test modules excepted) is longer than 80 physical lines,
//! counted from its `fn` line to its closing brace: one function per job.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)] // test code may fail loudly

mod common;

use std::path::{Path, PathBuf};

const MAX_LINES: usize = 80;

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).expect("src is readable") {
        let path = entry.expect("a directory entry").path();
        if path.is_dir() {
            rust_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

/// The braces of a line outside comments, strings and character literals: (opened, closed).
fn braces(line: &str) -> (usize, usize) {
    let (mut open, mut close, mut in_string) = (0, 0, false);
    let chars: Vec<char> = line.chars().collect();
    let mut i = 0;
    while i < chars.len() {
        let c = chars[i];
        if in_string {
            match c {
                '\\' => i += 1,
                '"' => in_string = false,
                _ => {}
            }
        } else {
            match c {
                '/' if chars.get(i + 1) == Some(&'/') => break,
                '"' => in_string = true,
                // A character literal such as '{' or '\''.
                '\'' if chars.get(i + 2) == Some(&'\'') => i += 2,
                '\'' if chars.get(i + 1) == Some(&'\\') && chars.get(i + 3) == Some(&'\'') => {
                    i += 3
                }
                '{' => open += 1,
                '}' => close += 1,
                _ => {}
            }
        }
        i += 1;
    }
    (open, close)
}

/// Lines of `#[cfg(test)]` modules, which may hold long test functions.
fn test_module_lines(lines: &[&str]) -> Vec<bool> {
    let mut skip = vec![false; lines.len()];
    let mut i = 0;
    while i < lines.len() {
        if lines[i].trim_start().starts_with("#[cfg(test)]")
            && lines.get(i + 1).is_some_and(|l| l.contains("mod "))
        {
            let (mut depth, mut started) = (0i64, false);
            for (j, line) in lines.iter().enumerate().skip(i + 1) {
                let (o, c) = braces(line);
                depth += o as i64 - c as i64;
                started |= o > 0;
                skip[j] = true;
                if started && depth == 0 {
                    i = j;
                    break;
                }
            }
        }
        i += 1;
    }
    skip
}

fn is_fn_line(line: &str) -> bool {
    let mut rest = line.trim_start();
    for prefix in [
        "pub(crate) ",
        "pub(super) ",
        "pub ",
        "const ",
        "async ",
        "unsafe ",
    ] {
        rest = rest.strip_prefix(prefix).unwrap_or(rest);
    }
    rest.starts_with("fn ")
}

fn long_functions(root: &Path) -> Vec<String> {
    let mut files = Vec::new();
    rust_files(&root.join("src"), &mut files);
    files.sort();
    let mut long = Vec::new();
    for f in &files {
        let text = std::fs::read_to_string(f).expect("a source file is readable");
        let lines: Vec<&str> = text.lines().collect();
        let skip = test_module_lines(&lines);
        for (i, line) in lines.iter().enumerate() {
            if skip[i] || !is_fn_line(line) {
                continue;
            }
            let (mut depth, mut started) = (0i64, false);
            for (j, l) in lines.iter().enumerate().skip(i) {
                let (o, c) = braces(l);
                if !started && o == 0 && l.contains(';') {
                    break; // a declaration without a body
                }
                depth += o as i64 - c as i64;
                started |= o > 0;
                if started && depth <= 0 {
                    let n = j - i + 1;
                    if n > MAX_LINES {
                        let shown = f.strip_prefix(root).unwrap_or(f).display().to_string();
                        long.push(format!("{shown}:{}: {} lines: {}", i + 1, n, line.trim()));
                    }
                    break;
                }
            }
        }
    }
    long
}

#[test]
fn no_library_function_is_longer_than_80_lines() {
    let long = long_functions(&common::root());
    assert!(
        long.is_empty(),
        "split these along their seams (at most {MAX_LINES} lines each):\n{}",
        long.join("\n")
    );
}

#[test]
fn the_count_skips_strings_comments_and_test_modules() {
    assert_eq!(braces(r#"let s = "{"; // }"#), (0, 0));
    assert_eq!(braces("let c = '{'; if x { y }"), (1, 1));
    assert_eq!(braces(r"let c = '\''; {"), (1, 0));
    let lines = [
        "fn a() {}",
        "#[cfg(test)]",
        "mod tests {",
        "    fn t() {",
        "    }",
        "}",
        "fn b() {}",
    ];
    let skip = test_module_lines(&lines);
    assert_eq!(skip, [false, false, true, true, true, true, false]);
}
