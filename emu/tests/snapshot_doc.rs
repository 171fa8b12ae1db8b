//! `docs/snapshots.md` cannot go stale: its section tables list exactly the schema's types,
//! and for each, exactly its fields in order with their Rust type and the unit the field's doc
//! comment states (or exactly its enum names). A field added to the schema and not to the
//! page, a unit changed in one place only, or a type documented that no longer exists, fails.
//! A field without a `[unit]` doc comment fails too: every value in the file has one.

use std::collections::BTreeMap;

const DOC: &str = include_str!("../../docs/snapshots.md");
const SCHEMA: [(&str, &str); 2] = [
    ("emu/src/snapshot/schema.rs", include_str!("../src/snapshot/schema.rs")),
    ("peripherals/src/state.rs", include_str!("../../peripherals/src/state.rs")),
];

/// One row: a struct field (name, type, unit) or an enum name (snake_case name, what it
/// holds, empty).
type Row = (String, String, String);

fn snake(name: &str) -> String {
    let mut s = String::new();
    for (i, c) in name.chars().enumerate() {
        if c.is_ascii_uppercase() && i > 0 {
            s.push('_');
        }
        s.push(c.to_ascii_lowercase());
    }
    s
}

/// Every serialised type of a schema file: name -> rows.
fn schema_types(file: &str, src: &str) -> BTreeMap<String, Vec<Row>> {
    let lines: Vec<&str> = src.lines().collect();
    let mut out = BTreeMap::new();
    let mut i = 0;
    while i < lines.len() {
        let l = lines[i];
        let head = l
            .strip_prefix("pub struct ")
            .map(|r| (true, r))
            .or_else(|| l.strip_prefix("pub enum ").map(|r| (false, r)));
        let Some((is_struct, rest)) = head.filter(|_| l.ends_with('{')) else {
            i += 1;
            continue;
        };
        let name = rest.trim_end_matches('{').trim().to_string();
        // The attributes above: only serialised types are part of the file.
        let attrs: Vec<&str> = lines[..i]
            .iter()
            .rev()
            .take_while(|a| a.starts_with("#[") || a.starts_with("///"))
            .copied()
            .collect();
        let serialised = attrs.iter().any(|a| a.contains("Serialize"));
        if !is_struct && serialised {
            assert!(
                attrs.iter().any(|a| a.contains("rename_all = \"snake_case\"")),
                "{file}: enum {name} must be written as snake_case names"
            );
        }
        let mut rows = Vec::new();
        let mut doc = String::new();
        i += 1;
        while !lines[i].starts_with('}') {
            let t = lines[i].trim();
            if let Some(d) = t.strip_prefix("///") {
                doc.push_str(d.trim());
                doc.push(' ');
            } else if is_struct {
                if let Some(f) = t.strip_prefix("pub ") {
                    let (field, ty) = f.trim_end_matches(',').split_once(": ").unwrap();
                    let unit = doc
                        .strip_prefix('[')
                        .and_then(|d| d.split_once(']'))
                        .filter(|(_, meaning)| !meaning.trim().is_empty())
                        .map(|(u, _)| u.to_string());
                    if serialised {
                        let unit = unit.unwrap_or_else(|| {
                            panic!("{file}: {name}.{field} has no `/// [unit] meaning` comment")
                        });
                        rows.push((field.to_string(), ty.to_string(), unit));
                    }
                    doc.clear();
                }
            } else if let Some(v) = t.strip_suffix(',') {
                let (variant, holds) = match v.split_once('(') {
                    Some((n, h)) => (n, h.trim_end_matches(')')),
                    None => (v, ""),
                };
                rows.push((snake(variant), holds.to_string(), String::new()));
                doc.clear();
            }
            i += 1;
        }
        if serialised {
            assert!(!rows.is_empty(), "{file}: {name} has no fields");
            out.insert(name, rows);
        }
        i += 1;
    }
    out
}

/// The page's tables under `### \`Name\`` headings: name -> rows (the unit column of an enum
/// row is empty).
fn documented() -> BTreeMap<String, Vec<Row>> {
    let mut out = BTreeMap::new();
    let sections = &DOC[DOC.find("\n## Sections").expect("a Sections part")..];
    for part in sections.split("\n### `").skip(1) {
        let name = part[..part.find('`').unwrap()].to_string();
        let mut rows = Vec::new();
        let mut is_struct = None;
        for line in part.lines() {
            if line.starts_with("| field |") {
                is_struct = Some(true);
            } else if line.starts_with("| variant |") {
                is_struct = Some(false);
            }
            let Some(row) = line.strip_prefix("| `") else { continue };
            let cells: Vec<&str> = row.split(" | ").map(str::trim).collect();
            let strip = |c: &str| c.trim_matches('`').to_string();
            match is_struct {
                Some(true) => {
                    assert_eq!(
                        cells.len(),
                        4,
                        "{name}: `{line}` is not field | type | unit | meaning"
                    );
                    assert!(cells[3].len() > 1, "{name}: `{line}` has no meaning");
                    rows.push((strip(cells[0]), strip(cells[1]), cells[2].to_string()));
                }
                Some(false) => {
                    assert_eq!(cells.len(), 3, "{name}: `{line}` is not variant | holds | meaning");
                    let holds = if cells[1] == "nothing" { String::new() } else { strip(cells[1]) };
                    rows.push((strip(cells[0]), holds, String::new()));
                }
                None => panic!("{name}: a row before the table's header"),
            }
        }
        assert!(out.insert(name.clone(), rows).is_none(), "{name} is documented twice");
    }
    out
}

#[test]
fn every_schema_type_field_type_and_unit_is_documented_and_nothing_else() {
    let mut code = BTreeMap::new();
    for (file, src) in SCHEMA {
        for (name, rows) in schema_types(file, src) {
            assert!(code.insert(name.clone(), rows).is_none(), "{name} is defined twice");
        }
    }
    assert!(code.len() > 40, "the schema parser found only {} types", code.len());
    let doc = documented();
    let names = |m: &BTreeMap<String, Vec<Row>>| m.keys().cloned().collect::<Vec<_>>();
    assert_eq!(names(&doc), names(&code), "types: docs/snapshots.md (left) against the code");
    for (name, rows) in &code {
        assert_eq!(&doc[name], rows, "{name}: docs/snapshots.md (left) against the code (right)");
    }
}

#[test]
fn the_page_states_the_version_this_build_writes() {
    let v = robo80_emu::snapshot::VERSION;
    assert!(DOC.contains(&format!("**The current version is {v}.**")), "docs/snapshots.md");
    assert!(DOC.contains(&format!("{{\"format\": \"robo80-snapshot\", \"version\": {v}, ")));
    assert!(DOC.contains(&format!("reads version {v} only")));
}

#[test]
fn every_unit_used_is_explained() {
    let units =
        &DOC[DOC.find("\n## Units").unwrap()..DOC.find("\n## What a loader checks").unwrap()];
    for (file, src) in SCHEMA {
        for (name, rows) in schema_types(file, src) {
            for (field, _, unit) in rows.iter().filter(|r| !r.2.is_empty()) {
                assert!(
                    units.contains(&format!("`{unit}`")),
                    "{name}.{field}: unit `{unit}` is not in the Units table"
                );
            }
        }
    }
}
