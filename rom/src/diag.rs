//! Diagnostics: located messages, rendered with codespan-reporting (file:line:col, the source
//! line and a caret under the offending text).

use codespan_reporting::diagnostic::{Diagnostic as CDiag, Label};
use codespan_reporting::files::SimpleFiles;
use codespan_reporting::term::{self, termcolor::NoColor};
use std::ops::Range;

#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Severity {
    Warning,
    Error,
}

/// One located message. `span` is a byte range in file `file`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Diagnostic {
    pub severity: Severity,
    pub file: usize,
    pub span: Range<usize>,
    pub message: String,
    pub notes: Vec<String>,
}

/// A source file the assembler read.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SourceFile {
    pub name: String,
    pub text: String,
}

/// Diagnostics together with the files they point into.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct Diagnostics {
    pub items: Vec<Diagnostic>,
    pub files: Vec<SourceFile>,
}

impl Diagnostics {
    pub fn errors(&self) -> impl Iterator<Item = &Diagnostic> {
        self.items.iter().filter(|d| d.severity == Severity::Error)
    }

    pub fn error_count(&self) -> usize {
        self.errors().count()
    }

    /// `file:line:col` of a diagnostic (1-based), for tests and short reports.
    pub fn location(&self, d: &Diagnostic) -> String {
        let Some(f) = self.files.get(d.file) else { return "?".into() };
        let at = d.span.start.min(f.text.len());
        let before = &f.text.as_bytes()[..at];
        let line = before.iter().filter(|&&b| b == b'\n').count() + 1;
        let line_start = before.iter().rposition(|&b| b == b'\n').map_or(0, |p| p + 1);
        let col = String::from_utf8_lossy(&before[line_start..]).chars().count() + 1;
        format!("{}:{}:{}", f.name, line, col)
    }

    /// Render all diagnostics as plain text (no colour).
    pub fn render(&self) -> String {
        let mut files = SimpleFiles::new();
        for f in &self.files {
            files.add(f.name.clone(), f.text.clone());
        }
        let config = term::Config::default();
        let mut out = NoColor::new(Vec::new());
        for d in &self.items {
            let Some(f) = self.files.get(d.file) else { continue };
            let span = clamp(&f.text, &d.span);
            let cd = match d.severity {
                Severity::Error => CDiag::error(),
                Severity::Warning => CDiag::warning(),
            };
            let cd = cd
                .with_message(d.message.clone())
                .with_labels(vec![Label::primary(d.file, span)])
                .with_notes(d.notes.clone());
            if term::emit(&mut out, &config, &files, &cd).is_err() {
                let loc = self.location(d);
                let _ = std::io::Write::write_fmt(
                    &mut out,
                    format_args!("error: {loc}: {}\n", d.message),
                );
            }
        }
        String::from_utf8_lossy(&out.into_inner()).into_owned()
    }
}

impl std::fmt::Display for Diagnostics {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.render())
    }
}

/// A span inside `text`, on character boundaries.
fn clamp(text: &str, span: &Range<usize>) -> Range<usize> {
    let mut s = span.start.min(text.len());
    let mut e = span.end.clamp(s, text.len());
    while !text.is_char_boundary(s) {
        s -= 1;
    }
    while !text.is_char_boundary(e) {
        e += 1;
    }
    s..e
}
