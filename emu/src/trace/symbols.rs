//! A ROM's symbols as a trace and a debugger use them: addresses as `name+offset`, names and
//! ranges back to addresses.
//!
//! Which symbols name addresses: labels anywhere, and EQUs that point into RAM (the
//! firmware's variables are EQUs there). An EQU in the ROM's range is usually a constant
//! (`SPEED_TURN equ 10`), not a place, so it labels nothing. When the kinds are unknown (a
//! binary ROM with a bare symbol file) every symbol counts.

use crate::board::memory::RAM_START;
use crate::firmware::Builtin;
use std::collections::BTreeMap;

/// One symbol: name, value, whether it may label an address.
#[derive(Clone, Debug, PartialEq, Eq)]
struct Entry {
    value: u16,
    labels: bool,
}

/// Symbols by name and address-naming symbols by address.
#[derive(Clone, Debug, Default)]
pub struct SymbolMap {
    by_name: BTreeMap<String, Entry>,
    /// Address -> the first (by name) symbol labelling it.
    by_addr: BTreeMap<u16, String>,
}

impl SymbolMap {
    /// From (name, value, is a label) triples; values outside 0..=FFFFh are kept by name only
    /// if they fit, else dropped.
    pub fn new<S: Into<String>>(symbols: impl IntoIterator<Item = (S, i64, bool)>) -> Self {
        let mut m = SymbolMap::default();
        let mut pending = Vec::new();
        for (name, value, is_label) in symbols {
            let Ok(value) = u16::try_from(value) else { continue };
            let labels = is_label || value >= RAM_START;
            let name = name.into();
            m.by_name.insert(name.clone(), Entry { value, labels: labels || is_label });
            if labels {
                pending.push((value, rank(&name, is_label), name));
            }
        }
        // Several names for one address: labels first, then variables (lower case) before
        // constants (upper case), then by name.
        pending.sort();
        for (value, _, name) in pending {
            m.by_addr.entry(value).or_insert(name);
        }
        m
    }

    /// A builtin ROM's symbols, with their kinds.
    pub fn from_builtin(b: &Builtin) -> Self {
        SymbolMap::new(b.symbols.iter().map(|&(n, v)| (n, v, b.labels.contains(&n))))
    }

    /// An assembled ROM's symbols, with their kinds.
    pub fn from_rom(rom: &robo80_rom::Rom) -> Self {
        SymbolMap::new(
            rom.symbols
                .iter()
                .map(|s| (s.name.as_str(), s.value, s.kind == robo80_rom::SymbolKind::Label)),
        )
    }

    /// Symbols of unknown kind (name -> value): all label addresses.
    pub fn from_values<'a>(symbols: impl IntoIterator<Item = (&'a String, &'a u16)>) -> Self {
        SymbolMap::new(symbols.into_iter().map(|(n, &v)| (n.as_str(), v as i64, true)))
    }

    /// Symbols read from a symbol file, with the `NAME:` marks `robo80 asm --symbols` gives
    /// its labels (docs/testing.md, "Symbol files"): a marked symbol is a label, an unmarked
    /// one a constant (an EQU; into RAM it is a variable and still labels). A file with no
    /// mark at all (hand-written, or from another tool) says nothing of kinds: every symbol
    /// may label, as [`SymbolMap::from_values`].
    pub fn from_symbol_file(list: Vec<(String, i64, bool)>) -> Self {
        let marked = list.iter().any(|&(_, _, label)| label);
        SymbolMap::new(list.into_iter().map(|(n, v, label)| (n, v, label || !marked)))
    }

    /// The symbols of robot `robot` of a simulation built from `scenario`: a builtin's with
    /// their kinds; for a ROM file, those of a `.sym` file beside it (`robo80 asm --symbols`,
    /// read bounded by [`crate::limits::SYMBOLS`], kinds from its marks), else whatever the
    /// simulation knows. A symbol file that cannot be read or parsed is an error naming it.
    pub fn for_robot(
        scenario: &crate::scenario::Scenario,
        sim: &crate::sim::Sim,
        robot: usize,
    ) -> Result<Self, String> {
        use crate::scenario::RomSource;
        let known = || {
            sim.robots.get(robot).map(|r| SymbolMap::from_values(&r.symbols)).unwrap_or_default()
        };
        Ok(match scenario.robots.get(robot).map(|r| &r.rom) {
            Some(RomSource::Builtin(name)) => {
                crate::firmware::builtin(name).map(SymbolMap::from_builtin).unwrap_or_default()
            }
            Some(RomSource::File(path))
                if path.extension().is_some_and(|e| e.eq_ignore_ascii_case("asm")) =>
            {
                // Z80 source: assembled again here for its symbols' kinds, so a port constant
                // (`MOTOR_RIGHT equ 31h`) never names the code at 0031h. (The simulation
                // assembled the same file; an error here leaves what it knows.)
                match robo80_rom::assemble_file(path) {
                    Ok(asm) => SymbolMap::from_rom(&asm.rom),
                    Err(_) => known(),
                }
            }
            Some(RomSource::File(path)) => {
                // As the simulation read it (`sim::symbol_file`): only a regular file, so a
                // pipe or a device named x.sym is not waited on.
                let sym = path.with_extension("sym");
                if sym == *path || !sym.is_file() {
                    return Ok(known());
                }
                let named = |e: String| format!("{}: {e}", sym.display());
                let text = crate::limits::read_text(&sym, crate::limits::SYMBOLS)
                    .map_err(|e| named(e.to_string()))?;
                let list =
                    robo80_rom::parse_symbols_marked(&text).map_err(|e| named(e.to_string()))?;
                SymbolMap::from_symbol_file(list)
            }
            None => SymbolMap::default(),
        })
    }

    /// The symbol labelling exactly `addr`.
    pub fn label_at(&self, addr: u16) -> Option<&str> {
        self.by_addr.get(&addr).map(String::as_str)
    }

    /// `addr` as `name+offset` (hex offset) from the nearest label at or below it in the same
    /// memory (ROM or RAM), or `None` if none is there.
    pub fn locate(&self, addr: u16) -> Option<String> {
        let floor = if addr >= RAM_START { RAM_START } else { 0 };
        let (&base, name) = self.by_addr.range(floor..=addr).next_back()?;
        Some(if base == addr { name.clone() } else { format!("{name}+{:X}h", addr - base) })
    }

    /// The value of `name`.
    pub fn value(&self, name: &str) -> Option<u16> {
        self.by_name.get(name).map(|e| e.value)
    }

    /// The addresses from label `name` up to the next label (the routine or variable it
    /// names), inclusive.
    pub fn range_of(&self, name: &str) -> Option<(u16, u16)> {
        let e = self.by_name.get(name).filter(|e| e.labels)?;
        let ceiling = if e.value >= RAM_START { 0xFFFF } else { RAM_START - 1 };
        let end = match self.by_addr.range(e.value.saturating_add(1)..).next() {
            Some((&next, _)) if next <= ceiling => next - 1,
            _ => ceiling,
        };
        Some((e.value, end))
    }

    /// An address as a user writes it: `1234h`, `0x1234`, `$1234`, decimal, a symbol, or
    /// `symbol+N` / `symbol-N` with N in any of those forms.
    pub fn parse_addr(&self, text: &str) -> Result<u16, String> {
        let text = text.trim();
        if let Some(v) = parse_number(text) {
            return u16::try_from(v).map_err(|_| format!("`{text}` is not a 16-bit address"));
        }
        let (name, off) = match text.find(['+', '-']) {
            Some(k) if k > 0 => {
                let n = parse_number(text[k + 1..].trim())
                    .ok_or_else(|| format!("`{text}`: bad offset"))?;
                (text[..k].trim(), if &text[k..k + 1] == "-" { -n } else { n })
            }
            _ => (text, 0),
        };
        let base = self.value(name).ok_or_else(|| format!("no symbol `{name}` in the ROM"))?;
        u16::try_from(base as i64 + off).map_err(|_| format!("`{text}` is not a 16-bit address"))
    }

    /// `LO-HI` (inclusive), `LO..HI` or a single label's range; ends as in
    /// [`SymbolMap::parse_addr`].
    pub fn parse_range(&self, text: &str) -> Result<(u16, u16), String> {
        let split = text.split_once("..").or_else(|| {
            // `-` separates a range unless it is a symbol's negative offset.
            text.split_once('-').filter(|(a, _)| parse_number(a.trim()).is_some())
        });
        let (lo, hi) = match split {
            Some((a, b)) => (self.parse_addr(a)?, self.parse_addr(b)?),
            None => {
                if let Some(r) = self.range_of(text.trim()) {
                    return Ok(r);
                }
                let a = self.parse_addr(text)?;
                (a, a)
            }
        };
        if lo > hi {
            return Err(format!("`{text}`: the range ends before it starts"));
        }
        Ok((lo, hi))
    }

    /// The disassembler's label callback: the label at an exact address.
    pub fn labeller(&self) -> impl Fn(u16) -> Option<String> + '_ {
        |a| self.label_at(a).map(str::to_string)
    }
}

/// Preference among names of one address (smaller first).
fn rank(name: &str, is_label: bool) -> u8 {
    let constant = !name.chars().any(|c| c.is_ascii_lowercase());
    u8::from(!is_label) * 2 + u8::from(constant)
}

/// `1234h`, `0x1234`, `$1234`, `0b101`, or decimal.
pub fn parse_number(text: &str) -> Option<i64> {
    robo80_rom::parse_number(text)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn map() -> SymbolMap {
        SymbolMap::new([
            ("reset", 0x0000, true),
            ("main", 0x0040, true),
            ("control", 0x0050, true),
            ("SPEED", 10, false),
            ("ticks", 0x8018, false),
            ("tx_buf", 0x8020, false),
            ("RAM_START", 0x8000, false),
            ("r_fwd", 0x8000, false),
        ])
    }

    #[test]
    fn addresses_are_named_from_the_nearest_label_below_in_the_same_memory() {
        let m = map();
        assert_eq!(m.locate(0x0000).as_deref(), Some("reset"));
        // SPEED = 10 is a constant, not a place.
        assert_eq!(m.locate(0x000A).as_deref(), Some("reset+Ah"));
        assert_eq!(m.locate(0x0052).as_deref(), Some("control+2h"));
        assert_eq!(m.locate(0x8019).as_deref(), Some("ticks+1h"));
        // A variable's name before a constant's; RAM is not named from a ROM label.
        assert_eq!(m.locate(0x8000).as_deref(), Some("r_fwd"));
        assert_eq!(SymbolMap::new([("reset", 0, true)]).locate(0x8000), None);
    }

    #[test]
    fn ranges_and_addresses_parse() {
        let m = map();
        assert_eq!(m.parse_range("main"), Ok((0x40, 0x4F)));
        assert_eq!(m.parse_range("control"), Ok((0x50, 0x7FFF)));
        assert_eq!(m.parse_range("ticks"), Ok((0x8018, 0x801F)));
        assert_eq!(m.parse_range("0100h-0200h"), Ok((0x100, 0x200)));
        assert_eq!(m.parse_range("main..control+3"), Ok((0x40, 0x53)));
        assert_eq!(m.parse_addr("tx_buf+2"), Ok(0x8022));
        assert_eq!(m.parse_addr("control-1"), Ok(0x4F));
        assert!(m.parse_addr("nonesuch").unwrap_err().contains("nonesuch"));
        assert!(m.parse_range("0200h-0100h").is_err());
        assert!(m.parse_addr("10000h").is_err());
    }
}
