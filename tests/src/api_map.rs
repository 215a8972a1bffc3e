//! docs/api.md is one map of the public API: every name in the prelude, at the crate root
//! and at the top level of each public module of `bevy_grass_wind` (and the inspector's
//! crate root) is in its area's table, and the tables name nothing the code does not.
//! The names are read from the sources as the compiler would make them public: each
//! top-level `pub use` (its leaves, `x as y` as `y`, `path::{self}` as the path's last
//! segment) and each `pub struct`, `enum`, `fn`, `const`, `static`, `type`, `trait` and
//! `mod`; an item under `#[doc(hidden)]` is not part of the map. A glob re-export fails
//! the test: its names could not be listed.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

const KINDS: [&str; 7] = ["struct", "enum", "fn", "const", "static", "type", "trait"];

/// The leaves of a `use` tree such as `a::b::{C, D as E, f::{G}, self}`.
fn use_leaves(tree: &str, out: &mut Vec<String>) {
    let tree = tree.trim();
    if let Some(open) = tree.find('{') {
        let prefix = tree[..open].trim_end_matches("::");
        let inner = &tree[open + 1..tree.rfind('}').expect("a closing brace")];
        // Split at the commas outside nested braces.
        let (mut depth, mut start) = (0, 0);
        let mut parts = Vec::new();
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
        for part in parts.into_iter().map(str::trim).filter(|p| !p.is_empty()) {
            if part == "self" {
                let last = prefix.rsplit("::").next().expect("a path");
                out.push(last.to_string());
            } else {
                use_leaves(part, out);
            }
        }
        return;
    }
    assert!(
        !tree.ends_with('*'),
        "a glob re-export (`pub use {tree}`): its names cannot be mapped"
    );
    let name = match tree.split_once(" as ") {
        Some((_, alias)) => alias.trim(),
        None => tree.rsplit("::").next().expect("a path").trim(),
    };
    out.push(name.to_string());
}

/// What a module's source makes public at its top level (its lines already at the
/// module's own indentation): its names, and its public modules (a file's, and an inline
/// one's lines).
struct Module {
    names: BTreeSet<String>,
    files: Vec<String>,
    inline: Vec<(String, Vec<String>)>,
}

fn module(lines: &[String]) -> Module {
    let mut module = Module {
        names: BTreeSet::new(),
        files: Vec::new(),
        inline: Vec::new(),
    };
    let mut i = 0;
    while i < lines.len() {
        let line = &lines[i];
        // The attributes just above the item.
        let hidden = lines[..i]
            .iter()
            .rev()
            .take_while(|l| l.starts_with("#[") || l.starts_with("///"))
            .any(|l| l.starts_with("#[doc(hidden)]"));
        if let Some(rest) = line.strip_prefix("pub use ") {
            let mut tree = rest.to_string();
            while !tree.contains(';') {
                i += 1;
                tree.push_str(&lines[i]);
            }
            let tree = tree.split(';').next().expect("a use").to_string();
            if !hidden {
                let mut leaves = Vec::new();
                use_leaves(&tree, &mut leaves);
                module.names.extend(leaves);
            }
        } else if let Some(rest) = line.strip_prefix("pub mod ") {
            let name: String = rest
                .chars()
                .take_while(|c| c.is_alphanumeric() || *c == '_')
                .collect();
            if rest.trim_end().ends_with('{') {
                // An inline module: its lines to the closing brace at this indentation.
                let mut body = Vec::new();
                i += 1;
                while lines[i] != "}" {
                    body.push(
                        lines[i]
                            .strip_prefix("    ")
                            .unwrap_or(&lines[i])
                            .to_string(),
                    );
                    i += 1;
                }
                if !hidden {
                    module.inline.push((name.clone(), body));
                }
            } else if !hidden {
                module.files.push(name.clone());
            }
            if !hidden {
                module.names.insert(name);
            }
        } else if let Some(rest) = line.strip_prefix("pub ") {
            let mut words = rest.split_whitespace();
            let mut kind = words.next().unwrap_or("");
            if kind == "unsafe" || kind == "async" {
                kind = words.next().unwrap_or("");
            }
            if KINDS.contains(&kind) && !hidden {
                let name: String = words
                    .next()
                    .unwrap_or("")
                    .chars()
                    .take_while(|c| c.is_alphanumeric() || *c == '_')
                    .collect();
                module.names.insert(name);
            }
        }
        i += 1;
    }
    module
}

fn lines_of(path: &Path) -> Vec<String> {
    std::fs::read_to_string(path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .lines()
        .map(str::to_string)
        .collect()
}

/// Every public area of the crate at `src` named `root`: its path and its names.
fn areas(root: &str, src: &Path, out: &mut BTreeMap<String, BTreeSet<String>>) {
    let top = module(&lines_of(&src.join("lib.rs")));
    let mut todo: Vec<(String, PathBuf, Module)> = Vec::new();
    for name in &top.files {
        todo.push((
            format!("{root}::{name}"),
            src.join(name),
            file_module(src, name),
        ));
    }
    for (name, body) in &top.inline {
        todo.push((format!("{root}::{name}"), src.join(name), module(body)));
    }
    out.insert(root.to_string(), top.names);
    while let Some((path, dir, m)) = todo.pop() {
        for name in &m.files {
            todo.push((
                format!("{path}::{name}"),
                dir.join(name),
                file_module(&dir, name),
            ));
        }
        for (name, body) in &m.inline {
            todo.push((format!("{path}::{name}"), dir.join(name), module(body)));
        }
        out.insert(path, m.names);
    }
}

/// Module `name` of the folder `dir`: its `name/mod.rs`, else its `name.rs`.
fn file_module(dir: &Path, name: &str) -> Module {
    let nested = dir.join(name).join("mod.rs");
    let file = if nested.exists() {
        nested
    } else {
        dir.join(format!("{name}.rs"))
    };
    module(&lines_of(&file))
}

/// The names each `## \`path\`` section of docs/api.md lists in its table's first column.
fn documented(page: &str) -> BTreeMap<String, BTreeSet<String>> {
    let mut out: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    let mut area = None;
    for line in page.lines() {
        if let Some(heading) = line.strip_prefix("## ") {
            area = heading
                .trim()
                .strip_prefix('`')
                .and_then(|h| h.strip_suffix('`'))
                .map(str::to_string);
            if let Some(a) = &area {
                out.entry(a.clone()).or_default();
            }
            continue;
        }
        let (Some(area), Some(row)) = (&area, line.strip_prefix("| `")) else {
            continue;
        };
        let name = row.split('`').next().expect("a name");
        out.get_mut(area)
            .expect("the area")
            .insert(name.to_string());
    }
    out
}

#[test]
fn docs_api_md_names_every_public_name_and_no_other() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let mut code = BTreeMap::new();
    areas(
        "bevy_grass_wind",
        &root.join("crates/bevy_grass_wind/src"),
        &mut code,
    );
    let inspector = module(&lines_of(
        &root.join("crates/bevy_grass_wind_inspector/src/lib.rs"),
    ));
    code.insert("bevy_grass_wind_inspector".to_string(), inspector.names);
    let page = std::fs::read_to_string(root.join("docs/api.md")).expect("docs/api.md");
    let docs = documented(&page);
    let mut faults = Vec::new();
    for (area, names) in &code {
        let Some(listed) = docs.get(area) else {
            faults.push(format!(
                "docs/api.md has no section for `{area}` ({names:?})"
            ));
            continue;
        };
        for name in names.difference(listed) {
            faults.push(format!("`{area}::{name}` is public but not in docs/api.md"));
        }
        for name in listed.difference(names) {
            faults.push(format!(
                "docs/api.md lists `{area}::{name}`, which the code does not make public"
            ));
        }
    }
    for area in docs.keys().filter(|a| !code.contains_key(*a)) {
        faults.push(format!(
            "docs/api.md has a section for `{area}`, which is no public module"
        ));
    }
    assert!(faults.is_empty(), "{}", faults.join("\n"));
    let total: usize = code.values().map(BTreeSet::len).sum();
    assert!(
        total > 150,
        "the map reads {total} names: the parser found too few"
    );
}

#[test]
fn a_use_tree_gives_its_leaves() {
    let mut out = Vec::new();
    use_leaves("grass_wind::{self, A, b::{C, D as E}}", &mut out);
    assert_eq!(out, ["grass_wind", "A", "C", "E"]);
    let hidden = module(&[
        "#[doc(hidden)]".to_string(),
        "pub use a::Hidden;".to_string(),
        "/// Shown.".to_string(),
        "pub struct Shown;".to_string(),
        "pub(crate) struct Private;".to_string(),
    ]);
    assert_eq!(hidden.names.into_iter().collect::<Vec<_>>(), ["Shown"]);
}
