//! The Seven Dwarfs' EEPROM tables, built from a readable source: one line per mode and
//! sensor state.
//!
//! ```text
//! # comment
//! mode 0 "avoid"                   # a mode block: switches value 0..15 and a name
//! any   7     F7 F7                # DIR RANGE LEFT RIGHT
//! L     0-2   F7 R7
//! R     0-2   R7 F7
//! ```
//!
//! - DIR: `L` (nearest obstacle on the left, address bit 3 = 0), `R` (right, bit 3 = 1) or
//!   `any`.
//! - RANGE: the 3-bit range code, `0`..`7` (7 = nothing in range), a span `a-b`, or `any`.
//! - LEFT, RIGHT: a motor command: `F1`..`F7` forward at speed n/7, `R1`..`R7` reverse,
//!   `S` (or `F0`/`R0`) stop.
//!
//! Later lines override earlier ones within a mode, so a block can start with a default
//! (`any any F7 F7`) and refine it. Every mode that appears must end up defining all 16
//! sensor states; modes that never appear read `S S` (both motors stopped, 00h), as an erased
//! table must not drive the robot. Address = mode << 4 | DIR << 3 | RANGE; data = LEFT << 4 |
//! RIGHT with each nibble DIR (bit 3, 1 = forward) and SPEED (bits 2..0).

use std::fmt;

/// A located problem in a table source.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct TableError {
    pub file: String,
    pub line: usize,
    pub col: usize,
    pub message: String,
    pub source_line: String,
}

impl fmt::Display for TableError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(f, "{}:{}:{}: error: {}", self.file, self.line, self.col, self.message)?;
        writeln!(f, "  | {}", self.source_line)?;
        write!(f, "  | {}^", " ".repeat(self.col.saturating_sub(1)))
    }
}

/// Every problem found in a table source.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{}", self.errors.iter().map(|e| e.to_string()).collect::<Vec<_>>().join("\n"))]
pub struct TableErrors {
    pub errors: Vec<TableError>,
}

/// A built table: the 256-byte image and the names of the modes it defines.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct EepromTable {
    pub image: [u8; 256],
    pub modes: Vec<(u8, String)>,
}

/// One motor command as a 4-bit nibble.
fn motor(word: &str) -> Option<u8> {
    let w = word.to_ascii_uppercase();
    if w == "S" {
        return Some(0);
    }
    // By characters, not bytes: a word may start with any character (the fuzzer's "\u{c6}7"
    // once split inside one).
    let mut chars = w.chars();
    let dir = chars.next()?;
    let speed: u8 = chars.as_str().parse().ok().filter(|&s| s <= 7)?;
    match dir {
        'F' | 'R' if speed == 0 => Some(0),
        'F' => Some(0x08 | speed),
        'R' => Some(speed),
        _ => None,
    }
}

fn range_set(word: &str) -> Option<Vec<u8>> {
    if word.eq_ignore_ascii_case("any") {
        return Some((0..8).collect());
    }
    if let Some((a, b)) = word.split_once('-') {
        let a: u8 = a.parse().ok()?;
        let b: u8 = b.parse().ok()?;
        return (a <= b && b <= 7).then(|| (a..=b).collect());
    }
    let v: u8 = word.parse().ok()?;
    (v <= 7).then(|| vec![v])
}

fn dir_set(word: &str) -> Option<Vec<u8>> {
    match word.to_ascii_uppercase().as_str() {
        "L" => Some(vec![0]),
        "R" => Some(vec![1]),
        "ANY" => Some(vec![0, 1]),
        _ => None,
    }
}

/// Splits a line (comment removed) into words with their 1-based columns; a quoted string is
/// one word.
fn words(line: &str) -> Vec<(usize, String)> {
    let code = match line.find('#') {
        Some(i) => &line[..i],
        None => line,
    };
    let mut out = Vec::new();
    let mut chars = code.char_indices().peekable();
    while let Some(&(i, c)) = chars.peek() {
        if c.is_whitespace() {
            chars.next();
        } else if c == '"' {
            chars.next();
            let mut s = String::from("\"");
            for (_, c) in chars.by_ref() {
                s.push(c);
                if c == '"' {
                    break;
                }
            }
            out.push((i + 1, s));
        } else {
            let mut s = String::new();
            while let Some(&(_, c)) = chars.peek() {
                if c.is_whitespace() {
                    break;
                }
                s.push(c);
                chars.next();
            }
            out.push((i + 1, s));
        }
    }
    out
}

/// Builds the 256-byte image from table source `text` (named `file` in errors). Reports
/// every error, not just the first.
pub fn build_table(file: &str, text: &str) -> Result<EepromTable, TableErrors> {
    let mut image = [0u8; 256];
    let mut defined = [false; 256];
    let mut modes: Vec<(u8, String, usize)> = Vec::new();
    let mut errors = Vec::new();
    let mut current: Option<u8> = None;
    let err = |line: usize, col: usize, message: String, src: &str| TableError {
        file: file.to_string(),
        line,
        col,
        message,
        source_line: src.to_string(),
    };
    for (n, raw) in text.lines().enumerate() {
        let line_no = n + 1;
        let w = words(raw);
        if w.is_empty() {
            continue;
        }
        if w[0].1.eq_ignore_ascii_case("mode") {
            let Some((col, num)) = w.get(1) else {
                errors.push(err(
                    line_no,
                    raw.len() + 1,
                    "expected a mode number 0..15".into(),
                    raw,
                ));
                continue;
            };
            match num.parse::<u8>().ok().filter(|&m| m <= 15) {
                Some(m) if modes.iter().any(|x| x.0 == m) => {
                    errors.push(err(line_no, *col, format!("mode {m} is defined twice"), raw));
                    current = None;
                }
                Some(m) => {
                    let name =
                        w.get(2).map(|(_, s)| s.trim_matches('"').to_string()).unwrap_or_default();
                    modes.push((m, name, line_no));
                    current = Some(m);
                }
                None => {
                    errors.push(err(
                        line_no,
                        *col,
                        format!("expected a mode number 0..15, found `{num}`"),
                        raw,
                    ));
                    current = None;
                }
            }
            continue;
        }
        let Some(mode) = current else {
            errors.push(err(
                line_no,
                w[0].0,
                "expected `mode N` before the first entry".into(),
                raw,
            ));
            continue;
        };
        if w.len() != 4 {
            let col = w.get(4).map_or(raw.len() + 1, |x| x.0);
            errors.push(err(
                line_no,
                col,
                format!("expected four fields `DIR RANGE LEFT RIGHT`, found {}", w.len()),
                raw,
            ));
            continue;
        }
        let dirs = dir_set(&w[0].1);
        let ranges = range_set(&w[1].1);
        let left = motor(&w[2].1);
        let right = motor(&w[3].1);
        let mut bad = false;
        if dirs.is_none() {
            errors.push(err(
                line_no,
                w[0].0,
                format!("expected DIR `L`, `R` or `any`, found `{}`", w[0].1),
                raw,
            ));
            bad = true;
        }
        if ranges.is_none() {
            errors.push(err(
                line_no,
                w[1].0,
                format!("expected RANGE 0..7, `a-b` or `any`, found `{}`", w[1].1),
                raw,
            ));
            bad = true;
        }
        for (k, m) in [(2, left), (3, right)] {
            if m.is_none() {
                errors.push(err(
                    line_no,
                    w[k].0,
                    format!(
                        "expected a motor command `F1`..`F7`, `R1`..`R7` or `S`, found `{}`",
                        w[k].1
                    ),
                    raw,
                ));
                bad = true;
            }
        }
        if bad {
            continue;
        }
        let data = left.unwrap_or(0) << 4 | right.unwrap_or(0);
        for &d in dirs.as_deref().unwrap_or(&[]) {
            for &r in ranges.as_deref().unwrap_or(&[]) {
                let addr = (mode << 4 | d << 3 | r) as usize;
                image[addr] = data;
                defined[addr] = true;
            }
        }
    }
    for (m, _, line_no) in &modes {
        let missing: Vec<String> = (0..16)
            .filter(|s| !defined[(*m as usize) << 4 | s])
            .map(|s| format!("{}{}", if s & 8 != 0 { "R" } else { "L" }, s & 7))
            .collect();
        if !missing.is_empty() {
            let src = text.lines().nth(line_no - 1).unwrap_or("");
            errors.push(err(
                *line_no,
                1,
                format!("mode {m} leaves sensor states undefined: {}", missing.join(" ")),
                src,
            ));
        }
    }
    if errors.is_empty() {
        Ok(EepromTable { image, modes: modes.into_iter().map(|(m, n, _)| (m, n)).collect() })
    } else {
        Err(TableErrors { errors })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn entries_encode_by_hand() {
        let src = "mode 2 \"t\"\nany any F7 F7\nL 0-1 F7 R3\nR 5 S R1\n";
        let t = build_table("t.dwarf", src).unwrap();
        // mode 2, L, range 0: address 0010_0_000 = 20h; F7 R3 = 1111 0011 = F3h.
        assert_eq!(t.image[0x20], 0xF3);
        assert_eq!(t.image[0x21], 0xF3);
        assert_eq!(t.image[0x22], 0xFF); // the default F7 F7
                                         // R, range 5: address 0010_1_101 = 2Dh; S R1 = 0000 0001.
        assert_eq!(t.image[0x2D], 0x01);
        // Modes never mentioned: stopped.
        assert_eq!(t.image[0x00], 0x00);
        assert_eq!(t.modes, vec![(2, "t".to_string())]);
    }

    #[test]
    fn every_error_is_located() {
        let src = "L 0 F7 F7\nmode 1\nX 0 F7 F7\nany 9 F7 Q2\nany any F7\n";
        let e = build_table("bad.dwarf", src).unwrap_err();
        let at: Vec<(usize, usize)> = e.errors.iter().map(|e| (e.line, e.col)).collect();
        // line 1: no mode yet; line 3: DIR; line 4: RANGE and RIGHT; line 5: three fields;
        // and mode 1 (line 2) is left incomplete.
        assert_eq!(at, vec![(1, 1), (3, 1), (4, 5), (4, 10), (5, 11), (2, 1)]);
        assert!(e.to_string().contains("bad.dwarf:4:10: error: expected a motor command"));
    }

    #[test]
    fn a_motor_word_that_starts_with_a_wide_character_is_an_error_not_a_panic() {
        // Found by the dwarf_table fuzz target: "\u{c6}7" was split at byte 1, inside the
        // two-byte character.
        let src = "mode 0 \"w\"\nany any \u{c6}7 F7\nany any F7 \u{20ac}\n";
        let e = build_table("wide.dwarf", src).unwrap_err();
        let at: Vec<(usize, usize)> = e.errors.iter().map(|e| (e.line, e.col)).collect();
        // Columns count bytes: line 3's euro sign starts at byte 12; and mode 0 (line 1) is
        // left incomplete.
        assert_eq!(at, vec![(2, 9), (3, 12), (1, 1)], "{e}");
        assert!(e.to_string().contains("found `\u{c6}7`"), "{e}");
    }
}
