//! The assembler driver: passes over the source until every label settles, directives,
//! conditionals, macros, includes, and emission into the 64 KiB address space.

use crate::diag::{Diagnostic, Diagnostics, Severity, SourceFile};
use crate::encode::{encode, is_mnemonic, Consts, Piece};
use crate::expr::{eval, ident, offset_in, parse_full_expr, EvalError, Expr, PError, Scope, Span};
use crate::syntax::{
    is_reserved, parse_operand, split_line, split_operands, strip_comment, Op, Operand,
};
use crate::{ListingLine, Rom, Symbol, SymbolKind};
use std::collections::BTreeMap;
use std::rc::Rc;

/// Limits that keep any input bounded in time and memory.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Limits {
    /// Passes before giving up on labels that keep moving.
    pub max_passes: u32,
    pub include_depth: u32,
    pub macro_depth: u32,
    /// Source lines (including macro expansions) processed per pass.
    pub lines_per_pass: u64,
    /// Longest line a macro expansion may produce.
    pub max_line_len: usize,
    /// Largest source or INCBIN file read.
    pub max_file_bytes: usize,
    /// Diagnostics kept before the rest are summarised.
    pub max_diagnostics: usize,
}

impl Default for Limits {
    fn default() -> Self {
        Limits {
            max_passes: 16,
            include_depth: 16,
            macro_depth: 32,
            lines_per_pass: 200_000,
            max_line_len: 4096,
            max_file_bytes: 8 << 20,
            max_diagnostics: 500,
        }
    }
}

/// Where INCLUDE and INCBIN files come from.
pub trait Loader {
    /// The file's bytes; a file longer than `max_bytes` is an error (and is not read whole).
    fn load(&self, path: &str, max_bytes: usize) -> Result<Vec<u8>, String>;
}

/// Reads files from the file system.
pub struct FsLoader;

impl Loader for FsLoader {
    fn load(&self, path: &str, max_bytes: usize) -> Result<Vec<u8>, String> {
        use std::io::Read;
        let file = std::fs::File::open(path).map_err(|e| e.to_string())?;
        let mut bytes = Vec::new();
        file.take(max_bytes as u64 + 1).read_to_end(&mut bytes).map_err(|e| e.to_string())?;
        if bytes.len() > max_bytes {
            return Err(format!("file is larger than {max_bytes} bytes"));
        }
        Ok(bytes)
    }
}

/// In-memory files, keyed by path (for tests, fuzzing and embedding).
#[derive(Debug, Clone, Default)]
pub struct MemLoader(pub BTreeMap<String, Vec<u8>>);

impl Loader for MemLoader {
    fn load(&self, path: &str, max_bytes: usize) -> Result<Vec<u8>, String> {
        let bytes = self.0.get(path).ok_or_else(|| "no such file".to_string())?;
        if bytes.len() > max_bytes {
            return Err(format!("file is larger than {max_bytes} bytes"));
        }
        Ok(bytes.clone())
    }
}

const DIRECTIVES: &[&str] = &[
    "=", "ALIGN", "ASSERT", "BLOCK", "BYTE", "DB", "DEFB", "DEFL", "DEFM", "DEFS", "DEFW", "DS",
    "DW", "ELSE", "END", "ENDIF", "ENDM", "ENDMACRO", "EQU", "IF", "IFDEF", "IFNDEF", "INCBIN",
    "INCLUDE", "MACRO", "ORG", "WORD",
];

fn is_directive(w: &str) -> bool {
    let up = w.to_ascii_uppercase();
    DIRECTIVES.contains(&up.as_str())
}

/// A line as the passes see it: its (possibly macro-substituted) text and where it came from.
#[derive(Debug, Clone)]
struct Line {
    file: usize,
    line_no: usize,
    text: String,
    /// The line's range in the file.
    file_span: Span,
    /// `text` is the file text (spans map exactly); otherwise spans map to the whole line.
    exact: bool,
    /// Where the macro expansion this line came from was invoked (innermost first).
    context: Option<Rc<Origin>>,
}

/// One macro invocation in a chain of expansions.
#[derive(Debug)]
struct Origin {
    note: String,
    parent: Option<Rc<Origin>>,
}

#[derive(Debug)]
struct Macro {
    params: Vec<String>,
    body: Vec<Line>,
}

/// State that lives across passes: the files read.
struct Ctx<'l> {
    files: Vec<SourceFile>,
    by_path: BTreeMap<String, usize>,
    loader: &'l dyn Loader,
    limits: Limits,
}

impl Ctx<'_> {
    fn lines_of(&self, file: usize) -> Vec<Line> {
        let text = &self.files[file].text;
        let mut out = Vec::new();
        let mut start = 0;
        for (n, raw) in text.split('\n').enumerate() {
            let end = start + raw.len();
            let body = raw.strip_suffix('\r').unwrap_or(raw);
            out.push(Line {
                file,
                line_no: n + 1,
                text: body.to_string(),
                file_span: start..start + body.len(),
                exact: true,
                context: None,
            });
            start = end + 1;
        }
        out
    }

    fn load(&mut self, path: &str) -> Result<usize, String> {
        if let Some(&id) = self.by_path.get(path) {
            return Ok(id);
        }
        let bytes = self.loader.load(path, self.limits.max_file_bytes)?;
        let id = self.files.len();
        self.files.push(SourceFile {
            name: path.to_string(),
            text: String::from_utf8_lossy(&bytes).into_owned(),
        });
        self.by_path.insert(path.to_string(), id);
        Ok(id)
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct SymDef {
    value: i64,
    kind: SymbolKind,
}

struct Cond {
    /// This branch is being assembled.
    active: bool,
    /// Some branch of this IF has been taken.
    taken: bool,
    seen_else: bool,
    /// The enclosing region was active.
    parent: bool,
    at: Line,
}

struct Pass<'c, 'l> {
    ctx: &'c mut Ctx<'l>,
    final_: bool,
    prev: &'c BTreeMap<String, SymDef>,
    syms: BTreeMap<String, SymDef>,
    pc: i64,
    mem: Vec<u8>,
    written: Vec<bool>,
    diags: Vec<Diagnostic>,
    dropped_diags: usize,
    listing: Vec<ListingLine>,
    global: String,
    macros: BTreeMap<String, Rc<Macro>>,
    expansions: u64,
    lines_left: u64,
    ended: bool,
    /// The line budget ran out: more passes would only repeat that.
    exhausted: bool,
}

struct View<'a> {
    syms: &'a BTreeMap<String, SymDef>,
    prev: &'a BTreeMap<String, SymDef>,
    global: &'a str,
    pc: i64,
}

impl View<'_> {
    fn qualify(&self, name: &str) -> String {
        if name.starts_with('.') {
            format!("{}{}", self.global, name)
        } else {
            name.to_string()
        }
    }
}

impl Scope for View<'_> {
    fn lookup(&self, name: &str) -> Option<i64> {
        let q = self.qualify(name);
        self.syms.get(&q).or_else(|| self.prev.get(&q)).map(|s| s.value)
    }
    fn here(&self) -> i64 {
        self.pc
    }
}

impl Consts for View<'_> {
    fn value(&self, e: &Expr) -> Option<i64> {
        eval(e, self).ok()
    }
}

const TRUNCATE_LISTING: usize = 256;

impl<'c, 'l> Pass<'c, 'l> {
    fn new(ctx: &'c mut Ctx<'l>, prev: &'c BTreeMap<String, SymDef>, final_: bool) -> Self {
        let lines_left = ctx.limits.lines_per_pass;
        Pass {
            ctx,
            final_,
            prev,
            syms: BTreeMap::new(),
            pc: 0,
            mem: vec![0; 0x10000],
            written: vec![false; 0x10000],
            diags: Vec::new(),
            dropped_diags: 0,
            listing: Vec::new(),
            global: String::new(),
            macros: BTreeMap::new(),
            expansions: 0,
            lines_left,
            ended: false,
            exhausted: false,
        }
    }

    fn view(&self) -> View<'_> {
        View { syms: &self.syms, prev: self.prev, global: &self.global, pc: self.pc }
    }

    fn diag(&mut self, sev: Severity, line: &Line, span: Span, msg: impl Into<String>) {
        if self.diags.len() >= self.ctx.limits.max_diagnostics {
            self.dropped_diags += 1;
            return;
        }
        let span = if line.exact {
            line.file_span.start + span.start..line.file_span.start + span.end
        } else {
            line.file_span.clone()
        };
        let mut notes = Vec::new();
        if !line.exact {
            notes.push(format!("in the expanded line: {}", line.text.trim()));
        }
        let mut origin = line.context.as_deref();
        while let Some(o) = origin {
            if notes.len() >= 8 {
                notes.push("... (more expansions)".into());
                break;
            }
            notes.push(o.note.clone());
            origin = o.parent.as_deref();
        }
        self.diags.push(Diagnostic {
            severity: sev,
            file: line.file,
            span,
            message: msg.into(),
            notes,
        });
    }

    fn error(&mut self, line: &Line, span: Span, msg: impl Into<String>) {
        self.diag(Severity::Error, line, span, msg);
    }

    fn perror(&mut self, line: &Line, e: PError) {
        self.error(line, e.at..e.at + e.len, format!("expected {}", e.expected));
    }

    /// Evaluate, reporting undefined symbols (final pass) or noting them (earlier passes).
    fn value(&mut self, line: &Line, e: &Expr) -> Option<i64> {
        let r = eval(e, &self.view());
        match r {
            Ok(v) => Some(v),
            Err(EvalError::Undefined(name, span)) => {
                if self.final_ {
                    let q = self.view().qualify(&name);
                    self.error(line, span, format!("undefined symbol `{q}`; expected a label, EQU or DEFL defined somewhere in the program"));
                }
                None
            }
            Err(EvalError::DivByZero(span)) => {
                if self.final_ {
                    self.error(line, span, "division by zero; expected a non-zero divisor");
                }
                None
            }
        }
    }

    fn check_range(&mut self, line: &Line, span: Span, v: i64, lo: i64, hi: i64, what: &str) {
        if self.final_ && !(lo..=hi).contains(&v) {
            self.error(
                line,
                span,
                format!("value {v} is out of range for {what}; expected {lo}..{hi}"),
            );
        }
    }

    fn define(&mut self, line: &Line, span: Span, name: &str, value: i64, kind: SymbolKind) {
        if is_reserved(name) {
            self.error(line, span, format!("`{name}` is a register name; expected a label name"));
            return;
        }
        let q = self.view().qualify(name);
        if let Some(old) = self.syms.get(&q) {
            let both_defl = old.kind == SymbolKind::Defl && kind == SymbolKind::Defl;
            if !both_defl {
                self.error(line, span, format!("`{q}` is already defined; expected a new name (only DEFL / `=` symbols may be redefined)"));
                return;
            }
        }
        if kind != SymbolKind::Defl {
            let settled = self.prev.get(&q).is_some_and(|p| p.value == value);
            if self.final_ && !settled {
                self.error(line, span.clone(), format!("the value of `{q}` did not settle between passes; expected code whose size does not depend on later labels"));
            }
        }
        self.syms.insert(q, SymDef { value, kind });
    }

    fn emit(&mut self, line: &Line, span: Span, bytes: &[u8]) {
        if bytes.is_empty() {
            return;
        }
        if self.pc + bytes.len() as i64 > 0x10000 {
            self.error(line, span, format!("code runs past the end of the 64 KiB address space (at 0x{:X}); expected everything to fit in 0000h..FFFFh", self.pc));
            self.pc = 0x10000;
            return;
        }
        if self.final_ {
            let start = self.pc as usize;
            if let Some(k) = (0..bytes.len()).find(|&k| self.written[start + k]) {
                self.error(line, span, format!("this overwrites the byte at 0x{:04X}, which was already emitted; expected each address to be written once", start + k));
                return;
            }
            self.mem[start..start + bytes.len()].copy_from_slice(bytes);
            for w in &mut self.written[start..start + bytes.len()] {
                *w = true;
            }
        }
        self.pc += bytes.len() as i64;
    }

    fn list(&mut self, line: &Line, addr: Option<i64>, bytes: Vec<u8>) {
        if !self.final_ {
            return;
        }
        let mut source = line.text.clone();
        if source.len() > TRUNCATE_LISTING {
            let mut cut = TRUNCATE_LISTING;
            while !source.is_char_boundary(cut) {
                cut -= 1;
            }
            source.truncate(cut);
            source.push_str("...");
        }
        self.listing.push(ListingLine {
            file: self.ctx.files[line.file].name.clone(),
            line: line.line_no,
            addr: addr.and_then(|a| u16::try_from(a).ok()),
            bytes,
            source,
            expanded: line.context.is_some(),
        });
    }

    /// Run a sequence of lines (a file or a macro body).
    fn run(&mut self, lines: &[Line], inc_depth: u32, mac_depth: u32) {
        let mut conds: Vec<Cond> = Vec::new();
        let mut i = 0;
        while i < lines.len() && !self.ended {
            let line = &lines[i];
            i += 1;
            if self.lines_left == 0 {
                self.error(line, 0..line.text.len(), format!("more than {} lines in one pass (runaway macro expansion?); expected a smaller program", self.ctx.limits.lines_per_pass));
                self.ended = true;
                self.exhausted = true;
                break;
            }
            self.lines_left -= 1;
            let active = conds.last().is_none_or(|c| c.active);
            let text = strip_comment(&line.text);
            let parts = {
                let macros = &self.macros;
                let is_op = |w: &str| {
                    is_mnemonic(w)
                        || is_directive(w)
                        || macros.contains_key(&w.to_ascii_lowercase())
                };
                split_line(text, &is_op)
            };
            let parts = match parts {
                Ok(p) => p,
                Err(e) => {
                    if active {
                        self.perror(line, e);
                        self.list(line, None, Vec::new());
                    }
                    continue;
                }
            };
            let op_up = parts.op.map(|o| o.to_ascii_uppercase()).unwrap_or_default();
            let args_span = offset_in(&line.text, parts.args)
                ..offset_in(&line.text, parts.args) + parts.args.len();
            // Conditionals are followed even in inactive regions.
            match op_up.as_str() {
                "IF" | "IFDEF" | "IFNDEF" => {
                    let val = if active {
                        self.condition(line, &op_up, parts.args, args_span.clone())
                    } else {
                        false
                    };
                    conds.push(Cond {
                        active: active && val,
                        taken: val,
                        seen_else: false,
                        parent: active,
                        at: line.clone(),
                    });
                    if active {
                        self.list(line, None, Vec::new());
                    }
                    continue;
                }
                "ELSE" => {
                    match conds.last_mut() {
                        Some(c) if !c.seen_else => {
                            c.seen_else = true;
                            c.active = c.parent && !c.taken;
                            c.taken = true;
                        }
                        Some(_) => self.error(
                            line,
                            0..line.text.len(),
                            "a second ELSE for the same IF; expected ENDIF",
                        ),
                        None => self.error(
                            line,
                            0..line.text.len(),
                            "ELSE without IF; expected an IF before it",
                        ),
                    }
                    continue;
                }
                "ENDIF" => {
                    if conds.pop().is_none() {
                        self.error(
                            line,
                            0..line.text.len(),
                            "ENDIF without IF; expected an IF before it",
                        );
                    }
                    continue;
                }
                _ => {}
            }
            if !active {
                continue;
            }
            // Macro definition: capture the body up to the matching ENDM.
            if op_up == "MACRO" {
                let (name, params) = match parts.label {
                    Some(l) => (Some(l.to_string()), parts.args.to_string()),
                    None => {
                        let mut it = parts.args.splitn(2, [',', ' ', '\t']);
                        (
                            it.next().filter(|s| !s.is_empty()).map(str::to_string),
                            it.next().unwrap_or("").to_string(),
                        )
                    }
                };
                let start = i;
                let mut depth = 1;
                while i < lines.len() {
                    let w = first_word(strip_comment(&lines[i].text));
                    i += 1;
                    match w.as_str() {
                        "MACRO" => depth += 1,
                        "ENDM" | "ENDMACRO" => {
                            depth -= 1;
                            if depth == 0 {
                                break;
                            }
                        }
                        _ => {}
                    }
                }
                if depth != 0 {
                    self.error(
                        line,
                        0..line.text.len(),
                        "MACRO without ENDM; expected ENDM before the end of the file",
                    );
                    return;
                }
                let body = lines[start..i - 1].to_vec();
                let Some(name) = name.filter(|n| ident(n).is_ok_and(|(r, _)| r.is_empty())) else {
                    self.error(
                        line,
                        0..line.text.len(),
                        "expected a macro name: `name MACRO p1,p2` or `MACRO name p1,p2`",
                    );
                    continue;
                };
                let key = name.to_ascii_lowercase();
                if is_mnemonic(&key) || is_directive(&key) || self.macros.contains_key(&key) {
                    self.error(line, 0..line.text.len(), format!("`{name}` is already an instruction, directive or macro; expected a new macro name"));
                    continue;
                }
                let params: Vec<String> = params
                    .split(',')
                    .map(|p| p.trim().to_string())
                    .filter(|p| !p.is_empty())
                    .collect();
                self.macros.insert(key, Rc::new(Macro { params, body }));
                self.list(line, None, Vec::new());
                continue;
            }
            if op_up == "ENDM" || op_up == "ENDMACRO" {
                self.error(
                    line,
                    0..line.text.len(),
                    "ENDM without MACRO; expected a MACRO before it",
                );
                continue;
            }
            let line_start_pc = self.pc;
            // Labels (EQU, DEFL and `=` define their own value).
            if let Some(label) = parts.label {
                let span = offset_in(&line.text, label)..offset_in(&line.text, label) + label.len();
                if !matches!(op_up.as_str(), "EQU" | "=" | "DEFL") {
                    if !label.starts_with('.') {
                        self.global = label.to_string();
                    }
                    let pc = self.pc;
                    self.define(line, span, label, pc, SymbolKind::Label);
                }
            }
            let Some(op) = parts.op else {
                self.list(line, parts.label.map(|_| line_start_pc), Vec::new());
                continue;
            };
            let op_span = offset_in(&line.text, op)..offset_in(&line.text, op) + op.len();
            if let Some(m) = self.macros.get(&op.to_ascii_lowercase()).cloned() {
                self.list(line, None, Vec::new());
                self.expand(line, op, &m, parts.args, inc_depth, mac_depth);
                continue;
            }
            if is_directive(op) {
                self.directive(
                    line,
                    &op_up,
                    parts.label,
                    parts.args,
                    args_span,
                    op_span,
                    inc_depth,
                    mac_depth,
                );
                continue;
            }
            self.instruction(line, op, op_span, parts.args);
        }
        for c in conds {
            self.error(
                &c.at,
                0..c.at.text.len(),
                "IF without ENDIF; expected ENDIF before the end of the file",
            );
        }
    }

    fn condition(&mut self, line: &Line, op: &str, args: &str, span: Span) -> bool {
        if op == "IF" {
            return match parse_full_expr(&line.text, args) {
                Ok(e) => self.value(line, &e).is_some_and(|v| v != 0),
                Err(e) => {
                    self.perror(line, e);
                    false
                }
            };
        }
        let name = args.trim();
        if ident(name).map_or(true, |(r, _)| !r.is_empty()) {
            self.error(line, span, format!("expected a symbol name after {op}"));
            return false;
        }
        let v = self.view();
        let q = v.qualify(name);
        let defined = self.syms.contains_key(&q);
        defined == (op == "IFDEF")
    }

    fn expand(
        &mut self,
        line: &Line,
        name: &str,
        m: &Macro,
        args: &str,
        inc_depth: u32,
        mac_depth: u32,
    ) {
        if mac_depth >= self.ctx.limits.macro_depth {
            self.error(line, 0..line.text.len(), format!("macros nested deeper than {} (a macro that calls itself?); expected an expansion that ends", self.ctx.limits.macro_depth));
            return;
        }
        let args = match split_operands(args) {
            Ok(a) => a,
            Err(e) => return self.perror(line, e),
        };
        if args.len() != m.params.len() {
            let at = offset_in(&line.text, name);
            self.error(
                line,
                at..at + name.len(),
                format!(
                    "macro `{name}` takes {} argument(s); expected {} but found {}",
                    m.params.len(),
                    m.params.len(),
                    args.len()
                ),
            );
            return;
        }
        self.expansions += 1;
        let note = format!(
            "in expansion of macro `{name}` at {}:{}",
            self.ctx.files[line.file].name, line.line_no
        );
        let context = Some(Rc::new(Origin { note, parent: line.context.clone() }));
        let mut body = Vec::with_capacity(m.body.len());
        for l in &m.body {
            let text = substitute(&l.text, &m.params, &args);
            if text.len() > self.ctx.limits.max_line_len {
                self.error(line, 0..line.text.len(), format!("macro expansion makes a line longer than {} characters; expected shorter arguments", self.ctx.limits.max_line_len));
                return;
            }
            let exact = l.exact && text == l.text;
            body.push(Line { text, exact, context: context.clone(), ..l.clone() });
        }
        let saved = std::mem::replace(
            &mut self.global,
            format!("{}@{}", name.to_ascii_lowercase(), self.expansions),
        );
        self.run(&body, inc_depth, mac_depth + 1);
        self.global = saved;
    }

    fn string_arg(&mut self, line: &Line, args: &str, span: Span) -> Option<String> {
        let t = args.trim();
        let inner = t
            .strip_prefix('"')
            .and_then(|s| s.strip_suffix('"'))
            .or_else(|| t.strip_prefix('\'').and_then(|s| s.strip_suffix('\'')))
            .or_else(|| (!t.is_empty() && !t.contains([' ', ','])).then_some(t));
        if inner.is_none() {
            self.error(line, span, "expected a file name in quotes");
        }
        inner.map(str::to_string)
    }

    fn resolve_path(&self, line: &Line, name: &str) -> String {
        let cur = &self.ctx.files[line.file].name;
        let dir = std::path::Path::new(cur).parent().map(|p| p.to_path_buf()).unwrap_or_default();
        let p = std::path::Path::new(name);
        if p.is_absolute() {
            name.to_string()
        } else {
            dir.join(p).to_string_lossy().into_owned()
        }
    }

    /// Operands of a data directive, each parsed; parse errors reported.
    fn operands(&mut self, line: &Line, args: &str) -> Option<Vec<Op>> {
        let parts = match split_operands(args) {
            Ok(p) => p,
            Err(mut e) => {
                e.at += offset_in(&line.text, args);
                self.perror(line, e);
                return None;
            }
        };
        let mut ops = Vec::new();
        let mut ok = true;
        for p in parts {
            match parse_operand(&line.text, p) {
                Ok(o) => ops.push(o),
                Err(e) => {
                    self.perror(line, e);
                    ok = false;
                }
            }
        }
        ok.then_some(ops)
    }

    fn expr_of(&mut self, line: &Line, op: &Op, what: &str) -> Option<Expr> {
        match &op.kind {
            Operand::Imm { expr, .. } | Operand::Mem(expr) => Some(expr.clone()),
            _ => {
                self.error(line, op.span.clone(), format!("expected {what}"));
                None
            }
        }
    }

    #[allow(clippy::too_many_arguments)]
    fn directive(
        &mut self,
        line: &Line,
        op: &str,
        label: Option<&str>,
        args: &str,
        args_span: Span,
        op_span: Span,
        inc_depth: u32,
        mac_depth: u32,
    ) {
        let start = self.pc;
        match op {
            "ORG" => {
                let Some(ops) = self.operands(line, args) else { return };
                let [o] = ops.as_slice() else {
                    return self.error(line, args_span, "expected one address after ORG");
                };
                if let Some(e) = self.expr_of(line, o, "an address") {
                    if let Some(v) = self.value(line, &e) {
                        if (0..=0xFFFF).contains(&v) {
                            self.pc = v;
                        } else {
                            self.error(
                                line,
                                o.span.clone(),
                                format!("ORG {v} is outside the address space; expected 0..65535"),
                            );
                        }
                    }
                }
                let pc = self.pc;
                self.list(line, Some(pc), Vec::new());
            }
            "EQU" | "=" | "DEFL" => {
                let Some(name) = label else {
                    return self.error(
                        line,
                        op_span,
                        format!("expected a symbol name before {op}"),
                    );
                };
                let span = offset_in(&line.text, name)..offset_in(&line.text, name) + name.len();
                match parse_full_expr(&line.text, args) {
                    Ok(e) => {
                        if let Some(v) = self.value(line, &e) {
                            let kind = if op == "EQU" { SymbolKind::Equ } else { SymbolKind::Defl };
                            self.define(line, span, name, v, kind);
                            self.list(line, Some(v), Vec::new());
                        }
                    }
                    Err(e) => self.perror(line, e),
                }
            }
            "DB" | "DEFB" | "DEFM" | "BYTE" | "DW" | "DEFW" | "WORD" => {
                let word = matches!(op, "DW" | "DEFW" | "WORD");
                let Some(ops) = self.operands(line, args) else { return };
                if ops.is_empty() {
                    return self.error(
                        line,
                        op_span,
                        format!("expected at least one value after {op}"),
                    );
                }
                let mut out = Vec::new();
                for o in &ops {
                    if let (Operand::Str(s), false) = (&o.kind, word) {
                        out.extend_from_slice(s);
                        continue;
                    }
                    let Some(e) = self.expr_of(
                        line,
                        o,
                        if word { "a 16-bit value" } else { "a byte value or a string" },
                    ) else {
                        continue;
                    };
                    let v = self.value(line, &e).unwrap_or(0);
                    if word {
                        self.check_range(line, o.span.clone(), v, -32768, 65535, "a word");
                        out.extend_from_slice(&(v as u16).to_le_bytes());
                    } else {
                        self.check_range(line, o.span.clone(), v, -128, 255, "a byte");
                        out.push(v as u8);
                    }
                }
                self.emit(line, args_span, &out);
                self.list(line, Some(start), out);
            }
            "DS" | "DEFS" | "BLOCK" | "ALIGN" => {
                let Some(ops) = self.operands(line, args) else { return };
                if ops.is_empty() || ops.len() > 2 {
                    return self.error(line, args_span, format!("expected {op} count[,fill]"));
                }
                let Some(ce) = self.expr_of(line, &ops[0], "a count") else { return };
                let Some(count) = self.value(line, &ce) else { return };
                let fill = match ops.get(1) {
                    Some(f) => {
                        let Some(fe) = self.expr_of(line, f, "a fill byte") else { return };
                        let v = self.value(line, &fe).unwrap_or(0);
                        self.check_range(line, f.span.clone(), v, -128, 255, "a fill byte");
                        v as u8
                    }
                    None => 0,
                };
                let n = if op == "ALIGN" {
                    if !(1..=0x10000).contains(&count) {
                        return self.error(
                            line,
                            ops[0].span.clone(),
                            format!("ALIGN {count}: expected an alignment 1..65536"),
                        );
                    }
                    (count - self.pc.rem_euclid(count)) % count
                } else {
                    if !(0..=0x10000 - self.pc).contains(&count) {
                        return self.error(line, ops[0].span.clone(), format!("{op} {count} does not fit; expected a count 0..{} (the rest of the address space)", 0x10000 - self.pc));
                    }
                    count
                };
                let bytes = vec![fill; n as usize];
                self.emit(line, args_span, &bytes);
                self.list(line, Some(start), bytes);
            }
            "ASSERT" => {
                let Some(ops) = self.operands(line, args) else { return };
                let Some(first) = ops.first() else {
                    return self.error(line, op_span, "expected a condition after ASSERT");
                };
                let Some(e) = self.expr_of(line, first, "a condition") else { return };
                let v = self.value(line, &e);
                if self.final_ && v == Some(0) {
                    let msg = match ops.get(1).map(|o| &o.kind) {
                        Some(Operand::Str(s)) => String::from_utf8_lossy(s).into_owned(),
                        _ => args.to_string(),
                    };
                    self.error(
                        line,
                        first.span.clone(),
                        format!("assertion failed: {msg}; expected a non-zero condition"),
                    );
                }
                self.list(line, None, Vec::new());
            }
            "INCLUDE" | "INCBIN" => {
                let Some(name) = self.string_arg(line, args, args_span.clone()) else { return };
                if op == "INCLUDE" && inc_depth >= self.ctx.limits.include_depth {
                    return self.error(line, args_span, format!("INCLUDE nested deeper than {} (a file that includes itself?); expected includes that end", self.ctx.limits.include_depth));
                }
                let path = self.resolve_path(line, &name);
                if op == "INCBIN" {
                    match self.ctx.loader.load(&path, 0x10000) {
                        Ok(bytes) => {
                            self.emit(line, args_span, &bytes);
                            self.list(line, Some(start), bytes);
                        }
                        Err(e) => self.error(
                            line,
                            args_span,
                            format!("cannot read `{path}`: {e}; expected a readable file"),
                        ),
                    }
                    return;
                }
                match self.ctx.load(&path) {
                    Ok(id) => {
                        self.list(line, None, Vec::new());
                        let lines = self.ctx.lines_of(id);
                        self.run(&lines, inc_depth + 1, mac_depth);
                    }
                    Err(e) => self.error(
                        line,
                        args_span,
                        format!("cannot read `{path}`: {e}; expected a readable file"),
                    ),
                }
            }
            "END" => {
                self.list(line, None, Vec::new());
                self.ended = true;
            }
            _ => self.error(line, op_span, format!("`{op}` is not allowed here")),
        }
    }

    fn instruction(&mut self, line: &Line, op: &str, op_span: Span, args: &str) {
        if !is_mnemonic(op) {
            let hint = if ident(args).is_ok_and(|(_, w)| is_mnemonic(w) || is_directive(w)) {
                " (a label in column 1 needs no indentation; an instruction needs blank space before it)"
            } else {
                ""
            };
            self.error(line, op_span, format!("unknown instruction `{op}`; expected a Z80 mnemonic, a directive or a macro name{hint}"));
            self.list(line, None, Vec::new());
            return;
        }
        let Some(ops) = self.operands(line, args) else {
            self.list(line, None, Vec::new());
            return;
        };
        let enc = {
            let view = self.view();
            encode(op, op_span.clone(), &ops, &view)
        };
        let enc = match enc {
            Ok(e) => e,
            Err(e) => {
                self.error(line, e.span, e.msg);
                self.list(line, None, Vec::new());
                return;
            }
        };
        if self.final_ {
            for (span, w) in &enc.warnings {
                self.diag(Severity::Warning, line, span.clone(), w.clone());
            }
        }
        let len: i64 = enc
            .pieces
            .iter()
            .map(|p| match p {
                Piece::Imm16(_) => 2,
                Piece::Check(_) => 0,
                _ => 1,
            })
            .sum();
        let mut out = Vec::with_capacity(len as usize);
        for p in &enc.pieces {
            match p {
                Piece::Byte(b) => out.push(*b),
                Piece::Imm8(e) => {
                    let v = self.value(line, e).unwrap_or(0);
                    self.check_range(line, e.span.clone(), v, -128, 255, "a byte");
                    out.push(v as u8);
                }
                Piece::Imm16(e) => {
                    let v = self.value(line, e).unwrap_or(0);
                    self.check_range(line, e.span.clone(), v, -32768, 65535, "a word");
                    out.extend_from_slice(&(v as u16).to_le_bytes());
                }
                Piece::Port(e) => {
                    let v = self.value(line, e).unwrap_or(0);
                    self.check_range(line, e.span.clone(), v, 0, 255, "a port number");
                    out.push(v as u8);
                }
                Piece::Disp(d) => {
                    let v = match d {
                        Some(e) => {
                            let v = self.value(line, e).unwrap_or(0);
                            self.check_range(
                                line,
                                e.span.clone(),
                                v,
                                -128,
                                127,
                                "an index displacement",
                            );
                            v
                        }
                        None => 0,
                    };
                    out.push(v as u8);
                }
                Piece::Rel(e) => {
                    let d = self.value(line, e).map_or(0, |t| t.wrapping_sub(self.pc + len));
                    if self.final_ && !(-128..=127).contains(&d) {
                        self.error(line, e.span.clone(), format!("relative jump distance {d} is out of range; expected a target within -128..127 bytes of the next instruction (use JP)"));
                    }
                    out.push(d as u8);
                }
                Piece::Check(e) => {
                    let _ = self.value(line, e);
                }
            }
        }
        let start = self.pc;
        self.emit(line, 0..line.text.len(), &out);
        self.list(line, Some(start), out);
    }
}

/// The first word of a line that is not a label (for finding ENDM while capturing a macro).
fn first_word(text: &str) -> String {
    let t = text.trim_start();
    let Ok((rest, w)) = ident(t) else { return String::new() };
    let up = w.to_ascii_uppercase();
    if up == "ENDM" || up == "ENDMACRO" || up == "MACRO" {
        return up;
    }
    let rest = rest.strip_prefix(':').unwrap_or(rest).trim_start();
    ident(rest).map(|(_, w)| w.to_ascii_uppercase()).unwrap_or_default()
}

/// Replace whole-identifier occurrences of macro parameters (outside quotes).
fn substitute(text: &str, params: &[String], args: &[&str]) -> String {
    if params.is_empty() {
        return text.to_string();
    }
    let mut out = String::with_capacity(text.len());
    let mut quote: Option<char> = None;
    let mut chars = text.char_indices().peekable();
    while let Some((i, c)) = chars.next() {
        if let Some(q) = quote {
            out.push(c);
            if c == q {
                quote = None;
            }
            continue;
        }
        if c == ';' {
            out.push_str(&text[i..]);
            break;
        }
        if (c == '"' || c == '\'') && !out.to_ascii_uppercase().ends_with("AF") {
            quote = Some(c);
            out.push(c);
            continue;
        }
        if c.is_ascii_alphabetic() || c == '_' {
            let mut end = i + c.len_utf8();
            while let Some(&(j, d)) = chars.peek() {
                if d.is_ascii_alphanumeric() || d == '_' {
                    end = j + d.len_utf8();
                    chars.next();
                } else {
                    break;
                }
            }
            let word = &text[i..end];
            let prev_dot = text[..i].ends_with('.');
            match params.iter().position(|p| p.eq_ignore_ascii_case(word)) {
                Some(k) if !prev_dot => out.push_str(args[k]),
                _ => out.push_str(word),
            }
            continue;
        }
        out.push(c);
    }
    out
}

/// Assemble the file at `path`, reading includes from the file system.
pub fn assemble_file(path: &std::path::Path) -> Result<crate::Assembly, crate::AsmError> {
    assemble_with(&path.to_string_lossy(), None, &FsLoader, Limits::default())
}

/// Assemble `text` (named `name` in diagnostics); includes come from `loader`.
pub fn assemble_source(
    name: &str,
    text: &str,
    loader: &dyn Loader,
) -> Result<crate::Assembly, crate::AsmError> {
    assemble_with(name, Some(text), loader, Limits::default())
}

/// Assemble with explicit limits. With `text` `None` the main file is read through `loader`.
pub fn assemble_with(
    name: &str,
    text: Option<&str>,
    loader: &dyn Loader,
    limits: Limits,
) -> Result<crate::Assembly, crate::AsmError> {
    let mut ctx = Ctx { files: Vec::new(), by_path: BTreeMap::new(), loader, limits };
    let main = match text {
        Some(t) => {
            ctx.files.push(SourceFile { name: name.to_string(), text: t.to_string() });
            ctx.by_path.insert(name.to_string(), 0);
            0
        }
        None => match ctx.load(name) {
            Ok(id) => id,
            Err(e) => {
                return Err(crate::AsmError {
                    diagnostics: Diagnostics { items: Vec::new(), files: Vec::new() },
                    io: Some(format!("cannot read `{name}`: {e}")),
                })
            }
        },
    };
    let mut prev: BTreeMap<String, SymDef> = BTreeMap::new();
    let mut prev_passes = 0;
    loop {
        prev_passes += 1;
        let lines = ctx.lines_of(main);
        let mut pass = Pass::new(&mut ctx, &prev, false);
        pass.run(&lines, 0, 0);
        let (syms, exhausted) = (std::mem::take(&mut pass.syms), pass.exhausted);
        drop(pass);
        // A pass is a pure function of the previous pass's symbols: once it gives them back
        // unchanged, further passes would too (undefined symbols stay undefined).
        let settled = syms == prev;
        prev = syms;
        if settled || exhausted || prev_passes >= ctx.limits.max_passes {
            // One more pass, with every value known, that reports and emits.
            let lines = ctx.lines_of(main);
            let mut pass = Pass::new(&mut ctx, &prev, true);
            pass.run(&lines, 0, 0);
            let syms = std::mem::take(&mut pass.syms);
            return finish(pass, syms);
        }
    }
}

fn finish(
    pass: Pass<'_, '_>,
    syms: BTreeMap<String, SymDef>,
) -> Result<crate::Assembly, crate::AsmError> {
    let mut items = pass.diags;
    if pass.dropped_diags > 0 {
        if let Some(last) = items.last_mut() {
            last.notes.push(format!("{} more diagnostics not shown", pass.dropped_diags));
        }
    }
    let diagnostics = Diagnostics { items, files: pass.ctx.files.clone() };
    if diagnostics.error_count() > 0 {
        return Err(crate::AsmError { diagnostics, io: None });
    }
    let lo = pass.written.iter().position(|&w| w);
    let hi = pass.written.iter().rposition(|&w| w);
    let (origin, image) = match (lo, hi) {
        (Some(lo), Some(hi)) => (lo as u16, pass.mem[lo..=hi].to_vec()),
        _ => (0, Vec::new()),
    };
    let symbols =
        syms.into_iter().map(|(name, d)| Symbol { name, value: d.value, kind: d.kind }).collect();
    Ok(crate::Assembly {
        rom: Rom { origin, image, symbols, listing: pass.listing },
        warnings: diagnostics,
    })
}
