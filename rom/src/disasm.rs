//! Disassembler for every Z80 opcode, documented and undocumented, in Zilog syntax.
//!
//! Decoding follows the x/y/z/p/q split of the opcode (`xx yyy zzz`, `p = y >> 1`,
//! `q = y & 1`) as in Cristian Dinu, "Decoding Z80 Opcodes", and Sean Young, "The Undocumented
//! Z80 Documented". The output is source the assembler maps back to the same bytes:
//!
//! * an encoding the assembler would not produce for the printed text is printed as `DB`:
//!   a DD/FD prefix that changes nothing (`DD 00`, `DD DD`, `DD ED`), undefined ED opcodes
//!   (`ED 00`), ED mirrors (NEG `ED 4C`, RETN `ED 55`, IM `ED 4E`/`ED 66`/..., `ED 63`
//!   `LD (nn),HL`, `ED 6B`), and the DDCB BIT forms whose low bits are not 6
//!   (`DD CB d 40` behaves as `BIT 0,(IX+d)`);
//! * immediates are printed as `0xNN` / `0xNNNN`, displacements as signed decimals
//!   (`(IX+5)`, `(IX-3)`), relative jumps as the absolute target (or `$+n` when the target
//!   wraps around the address space);
//! * spellings: `SLL`, `IN F,(C)`, `OUT (C),0`, `IXH`/`IXL`/`IYH`/`IYL`, `ADD A,r`,
//!   `ADC A,r`, `SBC A,r` but `SUB r`, `AND r`, `XOR r`, `OR r`, `CP r`.

/// One disassembled instruction (or `DB` for bytes that are not one).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct DisLine {
    pub addr: u16,
    pub bytes: Vec<u8>,
    pub text: String,
}

const R: [&str; 8] = ["B", "C", "D", "E", "H", "L", "(HL)", "A"];
const CC: [&str; 8] = ["NZ", "Z", "NC", "C", "PO", "PE", "P", "M"];
const ALU: [&str; 8] = ["ADD A,", "ADC A,", "SUB ", "SBC A,", "AND ", "XOR ", "OR ", "CP "];
const ROT: [&str; 8] = ["RLC", "RRC", "RL", "RR", "SLA", "SRA", "SLL", "SRL"];

/// Symbol lookup for labelling addresses.
pub type Labels<'a> = &'a dyn Fn(u16) -> Option<String>;

/// No labels.
pub fn no_labels(_: u16) -> Option<String> {
    None
}

struct Dec<'a> {
    mem: &'a [u8],
    pos: usize,
    addr: u16,
    /// None, Some("IX") or Some("IY").
    idx: Option<&'static str>,
    used_idx: bool,
    labels: Labels<'a>,
}

/// Not enough bytes left.
struct Short;

impl Dec<'_> {
    fn byte(&mut self) -> Result<u8, Short> {
        let b = *self.mem.get(self.pos).ok_or(Short)?;
        self.pos += 1;
        Ok(b)
    }
    fn word(&mut self) -> Result<u16, Short> {
        let lo = self.byte()? as u16;
        let hi = self.byte()? as u16;
        Ok(lo | hi << 8)
    }
    fn n(&mut self) -> Result<String, Short> {
        Ok(format!("0x{:02X}", self.byte()?))
    }
    fn nn(&mut self) -> Result<String, Short> {
        let w = self.word()?;
        Ok((self.labels)(w).unwrap_or_else(|| format!("0x{w:04X}")))
    }
    fn disp(&mut self) -> Result<String, Short> {
        let d = self.byte()? as i8;
        let ix = self.idx.unwrap_or("IX");
        self.used_idx = true;
        Ok(if d < 0 { format!("({ix}{d})") } else { format!("({ix}+{d})") })
    }
    /// `r[z]`; with an index prefix H/L become IXH/IXL and (HL) becomes (IX+d), unless
    /// `plain` (the other operand is the memory one).
    fn r(&mut self, z: u8, plain: bool) -> Result<String, Short> {
        match (self.idx, z) {
            (Some(_), 6) => self.disp(),
            (Some(ix), 4 | 5) if !plain => {
                self.used_idx = true;
                Ok(format!("{ix}{}", if z == 4 { "H" } else { "L" }))
            }
            _ => Ok(R[z as usize].to_string()),
        }
    }
    fn hl(&mut self) -> &'static str {
        match self.idx {
            Some(ix) => {
                self.used_idx = true;
                ix
            }
            None => "HL",
        }
    }
    fn rp(&mut self, p: u8) -> &'static str {
        match p {
            0 => "BC",
            1 => "DE",
            2 => self.hl(),
            _ => "SP",
        }
    }
    fn rp2(&mut self, p: u8) -> &'static str {
        if p == 3 {
            "AF"
        } else {
            self.rp(p)
        }
    }
    fn rel(&mut self) -> Result<String, Short> {
        let e = self.byte()? as i8 as i32;
        let target = self.addr as i32 + 2 + e;
        Ok(if (0..=0xFFFF).contains(&target) {
            (self.labels)(target as u16).unwrap_or_else(|| format!("0x{target:04X}"))
        } else if e + 2 >= 0 {
            format!("$+{}", e + 2)
        } else {
            format!("$-{}", -(e + 2))
        })
    }

    /// Decode one instruction; `None` text means "not a canonical instruction: use DB".
    fn main(&mut self) -> Result<Option<String>, Short> {
        let op = self.byte()?;
        let (x, y, z) = (op >> 6, (op >> 3) & 7, op & 7);
        let (p, q) = (y >> 1, y & 1);
        let t = match x {
            0 => match z {
                0 => match y {
                    0 => "NOP".into(),
                    1 => "EX AF,AF'".into(),
                    2 => format!("DJNZ {}", self.rel()?),
                    3 => format!("JR {}", self.rel()?),
                    _ => format!("JR {},{}", CC[(y - 4) as usize], self.rel()?),
                },
                1 if q == 0 => {
                    let r = self.rp(p);
                    format!("LD {r},{}", self.nn()?)
                }
                1 => {
                    let h = self.hl();
                    let r = self.rp(p);
                    format!("ADD {h},{r}")
                }
                2 => match (q, p) {
                    (0, 0) => "LD (BC),A".into(),
                    (0, 1) => "LD (DE),A".into(),
                    (0, 2) => {
                        let h = self.hl();
                        format!("LD ({}),{h}", self.nn()?)
                    }
                    (0, _) => format!("LD ({}),A", self.nn()?),
                    (_, 0) => "LD A,(BC)".into(),
                    (_, 1) => "LD A,(DE)".into(),
                    (_, 2) => {
                        let h = self.hl();
                        format!("LD {h},({})", self.nn()?)
                    }
                    _ => format!("LD A,({})", self.nn()?),
                },
                3 => format!("{} {}", if q == 0 { "INC" } else { "DEC" }, self.rp(p)),
                4 => format!("INC {}", self.r(y, false)?),
                5 => format!("DEC {}", self.r(y, false)?),
                6 => {
                    let r = self.r(y, false)?;
                    format!("LD {r},{}", self.n()?)
                }
                _ => ["RLCA", "RRCA", "RLA", "RRA", "DAA", "CPL", "SCF", "CCF"][y as usize].into(),
            },
            1 if y == 6 && z == 6 => "HALT".into(),
            1 => {
                let mem = y == 6 || z == 6;
                let d = self.r(y, mem)?;
                let s = self.r(z, mem)?;
                format!("LD {d},{s}")
            }
            2 => format!("{}{}", ALU[y as usize], self.r(z, false)?),
            _ => match z {
                0 => format!("RET {}", CC[y as usize]),
                1 if q == 0 => format!("POP {}", self.rp2(p)),
                1 => match p {
                    0 => "RET".into(),
                    1 => "EXX".into(),
                    2 => format!("JP ({})", self.hl()),
                    _ => format!("LD SP,{}", self.hl()),
                },
                2 => format!("JP {},{}", CC[y as usize], self.nn()?),
                3 => match y {
                    0 => format!("JP {}", self.nn()?),
                    1 => return self.cb(),
                    2 => format!("OUT ({}),A", self.n()?),
                    3 => format!("IN A,({})", self.n()?),
                    4 => format!("EX (SP),{}", self.hl()),
                    5 => "EX DE,HL".into(),
                    6 => "DI".into(),
                    _ => "EI".into(),
                },
                4 => format!("CALL {},{}", CC[y as usize], self.nn()?),
                5 if q == 0 => format!("PUSH {}", self.rp2(p)),
                5 => match p {
                    0 => format!("CALL {}", self.nn()?),
                    2 if self.idx.is_none() => return self.ed(),
                    _ => return Ok(None), // a prefix after a prefix (or DD ED): the first is redundant
                },
                6 => format!("{}{}", ALU[y as usize], self.n()?),
                _ => format!("RST 0x{:02X}", y * 8),
            },
        };
        Ok(Some(t))
    }

    fn cb(&mut self) -> Result<Option<String>, Short> {
        if self.idx.is_some() {
            let d = self.disp()?;
            let op = self.byte()?;
            let (x, y, z) = (op >> 6, (op >> 3) & 7, op & 7);
            let copy = if z == 6 { String::new() } else { format!(",{}", R[z as usize]) };
            return Ok(match x {
                0 => Some(format!("{} {d}{copy}", ROT[y as usize])),
                1 if z == 6 => Some(format!("BIT {y},{d}")),
                1 => None,
                2 => Some(format!("RES {y},{d}{copy}")),
                _ => Some(format!("SET {y},{d}{copy}")),
            });
        }
        let op = self.byte()?;
        let (x, y, z) = (op >> 6, (op >> 3) & 7, op & 7);
        let r = R[z as usize];
        Ok(Some(match x {
            0 => format!("{} {r}", ROT[y as usize]),
            1 => format!("BIT {y},{r}"),
            2 => format!("RES {y},{r}"),
            _ => format!("SET {y},{r}"),
        }))
    }

    fn ed(&mut self) -> Result<Option<String>, Short> {
        let op = self.byte()?;
        let (x, y, z) = (op >> 6, (op >> 3) & 7, op & 7);
        let (p, q) = (y >> 1, y & 1);
        let rp = ["BC", "DE", "HL", "SP"][p as usize];
        Ok(match (x, z) {
            (1, 0) if y == 6 => Some("IN F,(C)".into()),
            (1, 0) => Some(format!("IN {},(C)", R[y as usize])),
            (1, 1) if y == 6 => Some("OUT (C),0".into()),
            (1, 1) => Some(format!("OUT (C),{}", R[y as usize])),
            (1, 2) => Some(format!("{} HL,{rp}", if q == 0 { "SBC" } else { "ADC" })),
            (1, 3) if p == 2 => None, // mirror of LD (nn),HL / LD HL,(nn)
            (1, 3) if q == 0 => Some(format!("LD ({}),{rp}", self.nn()?)),
            (1, 3) => Some(format!("LD {rp},({})", self.nn()?)),
            (1, 4) => (y == 0).then(|| "NEG".into()),
            (1, 5) => match y {
                0 => Some("RETN".into()),
                1 => Some("RETI".into()),
                _ => None,
            },
            (1, 6) => match y {
                0 => Some("IM 0".into()),
                2 => Some("IM 1".into()),
                3 => Some("IM 2".into()),
                _ => None,
            },
            (1, 7) => ["LD I,A", "LD R,A", "LD A,I", "LD A,R", "RRD", "RLD"]
                .get(y as usize)
                .map(|s| s.to_string()),
            (2, 0..=3) if y >= 4 => {
                let names = [
                    ["LDI", "CPI", "INI", "OUTI"],
                    ["LDD", "CPD", "IND", "OUTD"],
                    ["LDIR", "CPIR", "INIR", "OTIR"],
                    ["LDDR", "CPDR", "INDR", "OTDR"],
                ];
                Some(names[(y - 4) as usize][z as usize].into())
            }
            _ => None,
        })
    }
}

fn db(bytes: &[u8]) -> String {
    let list: Vec<String> = bytes.iter().map(|b| format!("0x{b:02X}")).collect();
    format!("DB {}", list.join(","))
}

/// Decode the instruction at the start of `mem` (which sits at `addr`).
/// Returns its length (at least 1) and its text.
pub fn decode(mem: &[u8], addr: u16, labels: Labels<'_>) -> (usize, String) {
    let Some(&first) = mem.first() else {
        return (0, String::new());
    };
    let idx = match first {
        0xDD => Some("IX"),
        0xFD => Some("IY"),
        _ => None,
    };
    let mut d = Dec { mem, pos: usize::from(idx.is_some()), addr, idx, used_idx: false, labels };
    match d.main() {
        Ok(Some(t)) if idx.is_none() || d.used_idx => (d.pos, t),
        // Redundant prefix: the prefix alone is a DB, the rest decodes on its own.
        Ok(Some(_)) => (1, db(&[first])),
        Ok(None) if idx.is_some() && d.pos == 2 => (1, db(&[first])),
        Ok(None) => (d.pos, db(&mem[..d.pos])),
        Err(Short) => (1, db(&[first])),
    }
}

/// Disassemble `mem` loaded at `org`.
pub fn disassemble(mem: &[u8], org: u16, labels: Labels<'_>) -> Vec<DisLine> {
    let mut out = Vec::new();
    let mut pos = 0usize;
    while pos < mem.len() {
        let addr = org.wrapping_add(pos as u16);
        let (len, text) = decode(&mem[pos..], addr, labels);
        out.push(DisLine { addr, bytes: mem[pos..pos + len].to_vec(), text });
        pos += len;
    }
    out
}

/// A name the assembler reads back as that symbol (not a register or condition).
fn usable_name(name: &str) -> bool {
    let reserved = crate::syntax::is_reserved(name)
        || ["NZ", "Z", "NC", "C", "PO", "PE", "P", "M"]
            .iter()
            .any(|c| c.eq_ignore_ascii_case(name));
    !reserved && crate::expr::ident(name).is_ok_and(|(rest, _)| rest.is_empty())
}

/// Disassembly as assembler source: `ORG`, label lines where a symbol names an instruction's
/// address, `EQU` lines (before the code) for symbols used as operands that name no
/// instruction start, and each instruction with its address and bytes as a comment. Names
/// that the assembler would read as registers or conditions are left out.
pub fn to_source(mem: &[u8], org: u16, labels: Labels<'_>) -> String {
    use std::cell::RefCell;
    use std::collections::BTreeMap;
    use std::fmt::Write;
    let named = |a: u16| labels(a).filter(|n| usable_name(n));
    let used: RefCell<BTreeMap<String, u16>> = RefCell::new(BTreeMap::new());
    let recording = |a: u16| {
        let n = named(a)?;
        used.borrow_mut().insert(n.clone(), a);
        Some(n)
    };
    let lines = disassemble(mem, org, &recording);
    let mut body = String::new();
    let mut placed = std::collections::BTreeSet::new();
    for line in &lines {
        if let Some(name) = named(line.addr) {
            let _ = writeln!(body, "{name}:");
            placed.insert(name);
        }
        let hex: Vec<String> = line.bytes.iter().map(|b| format!("{b:02X}")).collect();
        let _ = writeln!(body, "        {:<24}; {:04X}  {}", line.text, line.addr, hex.join(" "));
    }
    let mut s = String::new();
    for (name, addr) in used.borrow().iter() {
        if !placed.contains(name) {
            let _ = writeln!(s, "{name} EQU 0x{addr:04X}");
        }
    }
    let _ = writeln!(s, "        ORG 0x{org:04X}");
    s.push_str(&body);
    s
}
