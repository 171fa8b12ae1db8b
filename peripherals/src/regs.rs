//! Declarative port registers: each device lists its registers and their bit fields as data.
//! The tables are the typed API: each device exports its registers and fields as public
//! constants (e.g. [`crate::sonar::ctrl::START`]), the device code reads and writes its
//! register bits through them ([`Field::get`], [`Field::put`], [`Register::apply_write`], with
//! the access masks computed once, at compile time, by [`Register::new`]), the board decodes
//! ports and wires interrupts from [`crate::portmap`], and the same tables print the register
//! sections of `docs/hardware.md` ([`RegisterBlock::markdown`]) and the firmware's
//! `asm-learner/include/hw.inc`.

use std::fmt::Write as _;

/// How the CPU may touch a field.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Access {
    /// Read-only: writes are ignored.
    R,
    /// Write-only: an action or a value the device takes; reads return 0 in these bits.
    W,
    /// Read/write storage.
    RW,
    /// Read, write 1 to clear (writing 0 leaves it alone).
    W1C,
}

impl Access {
    fn label(self) -> &'static str {
        match self {
            Access::R => "R",
            Access::W => "W",
            Access::RW => "RW",
            Access::W1C => "W1C",
        }
    }
}

/// A named value of a field (e.g. the sonar's `SET` = 1, `LEFT`), unshifted.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct FieldValue {
    pub name: &'static str,
    pub value: u8,
}

/// One bit field of a register: bits `lsb ..= lsb + width - 1`.
#[derive(Clone, Copy, Debug)]
pub struct Field {
    pub name: &'static str,
    pub lsb: u8,
    pub width: u8,
    pub access: Access,
    pub doc: &'static str,
    /// Named values the field takes (firmware constants; may be empty).
    pub values: &'static [FieldValue],
}

impl Field {
    /// Field of `width` bits at `lsb`.
    pub const fn new(
        name: &'static str,
        lsb: u8,
        width: u8,
        access: Access,
        doc: &'static str,
    ) -> Field {
        Field { name, lsb, width, access, doc, values: &[] }
    }

    /// The same field with named values.
    pub const fn with_values(self, values: &'static [FieldValue]) -> Field {
        Field { values, ..self }
    }

    /// The field's bits within the byte.
    pub const fn mask(&self) -> u8 {
        (((1u16 << self.width) - 1) << self.lsb) as u8
    }

    /// The field's value in `reg`, shifted down.
    pub const fn get(&self, reg: u8) -> u8 {
        (reg & self.mask()) >> self.lsb
    }

    /// `reg` with this field replaced by `value` (extra high bits of `value` dropped).
    pub const fn put(&self, reg: u8, value: u8) -> u8 {
        (reg & !self.mask()) | ((value << self.lsb) & self.mask())
    }
}

/// One port register at `offset` from the device's base port. Built with [`Register::new`],
/// which computes the access masks once (at compile time for the `const` tables).
#[derive(Clone, Copy, Debug)]
pub struct Register {
    pub offset: u8,
    pub name: &'static str,
    pub doc: &'static str,
    pub fields: &'static [Field],
    /// Bits of the fields with each access kind, in the order R, W, RW, W1C.
    masks: [u8; 4],
}

/// OR of the masks of `fields` with access `access` (a `const` loop: iterators are not const).
const fn mask_of(fields: &[Field], access: Access) -> u8 {
    let mut m = 0;
    let mut i = 0;
    while i < fields.len() {
        if fields[i].access as u8 == access as u8 {
            m |= fields[i].mask();
        }
        i += 1;
    }
    m
}

impl Register {
    /// A register and its access masks.
    pub const fn new(
        offset: u8,
        name: &'static str,
        doc: &'static str,
        fields: &'static [Field],
    ) -> Register {
        let masks = [
            mask_of(fields, Access::R),
            mask_of(fields, Access::W),
            mask_of(fields, Access::RW),
            mask_of(fields, Access::W1C),
        ];
        Register { offset, name, doc, fields, masks }
    }

    /// Bits of the fields with access `access`.
    pub const fn mask(&self, access: Access) -> u8 {
        self.masks[access as usize]
    }

    /// Bits that read back (R, RW, W1C).
    pub const fn readable_mask(&self) -> u8 {
        self.mask(Access::R) | self.mask(Access::RW) | self.mask(Access::W1C)
    }

    /// The stored value after the CPU writes `value` over `old`: RW bits take the new value,
    /// W1C bits clear where `value` has a 1, R bits keep `old`, W bits (actions) are not
    /// stored, unused bits stay 0.
    #[inline]
    pub const fn apply_write(&self, old: u8, value: u8) -> u8 {
        (value & self.mask(Access::RW))
            | (old & self.mask(Access::W1C) & !value)
            | (old & self.mask(Access::R))
    }

    /// The field called `name`.
    pub fn field(&self, name: &str) -> Option<&'static Field> {
        self.fields.iter().find(|f| f.name == name)
    }
}

/// A device's whole register table.
#[derive(Clone, Copy, Debug)]
pub struct RegisterBlock {
    /// Marker name used in `docs/hardware.md` (`<!-- BEGIN generated:NAME -->`).
    pub device: &'static str,
    /// A one-line title.
    pub title: &'static str,
    pub registers: &'static [Register],
}

impl RegisterBlock {
    /// The register at `offset`.
    pub fn register(&self, offset: u8) -> Option<&'static Register> {
        self.registers.iter().find(|r| r.offset == offset)
    }

    /// The register called `name`.
    pub fn by_name(&self, name: &str) -> Option<&'static Register> {
        self.registers.iter().find(|r| r.name == name)
    }

    /// Checks the table is well formed: fields inside the byte, no overlaps, unique offsets
    /// and names. Returns a description of the first problem.
    pub fn validate(&self) -> Result<(), String> {
        for (i, r) in self.registers.iter().enumerate() {
            if self.registers[..i].iter().any(|o| o.offset == r.offset || o.name == r.name) {
                return Err(format!(
                    "{}: duplicate register {} / offset {}",
                    self.device, r.name, r.offset
                ));
            }
            let mut used = 0u8;
            for f in r.fields {
                if f.width == 0 || f.lsb as u16 + f.width as u16 > 8 {
                    return Err(format!(
                        "{}.{}.{}: field outside the byte",
                        self.device, r.name, f.name
                    ));
                }
                if used & f.mask() != 0 {
                    return Err(format!(
                        "{}.{}.{}: field overlaps another",
                        self.device, r.name, f.name
                    ));
                }
                used |= f.mask();
                for (k, v) in f.values.iter().enumerate() {
                    if u16::from(v.value) >> f.width != 0
                        || f.values[..k].iter().any(|o| o.name == v.name)
                    {
                        return Err(format!(
                            "{}.{}.{}.{}: value too wide for the field, or named twice",
                            self.device, r.name, f.name, v.name
                        ));
                    }
                }
            }
        }
        Ok(())
    }

    /// The Markdown the docs show for this block: per register a bit diagram (bit 7 on the
    /// left, `-` for unused bits) and a field table.
    pub fn markdown(&self) -> String {
        let mut s = String::new();
        let _ = writeln!(s, "**{}** (`{}`)\n", self.title, self.device);
        let _ = writeln!(s, "| Offset | Register | Description |");
        let _ = writeln!(s, "|---|---|---|");
        for r in self.registers {
            let _ = writeln!(s, "| `+{:#04x}` | {} | {} |", r.offset, r.name, r.doc);
        }
        for r in self.registers {
            let _ = writeln!(s, "\n`+{:#04x}` **{}**: {}\n", r.offset, r.name, r.doc);
            let _ = writeln!(s, "| 7 | 6 | 5 | 4 | 3 | 2 | 1 | 0 |");
            let _ = writeln!(s, "|---|---|---|---|---|---|---|---|");
            let mut cells = Vec::new();
            for bit in (0..8u8).rev() {
                let cell = match r.fields.iter().find(|f| f.mask() & (1 << bit) != 0) {
                    Some(f) if f.width == 1 => f.name.to_string(),
                    Some(f) => format!("{}[{}]", f.name, bit - f.lsb),
                    None => "-".to_string(),
                };
                cells.push(cell);
            }
            let _ = writeln!(s, "| {} |", cells.join(" | "));
            let _ = writeln!(s, "\n| Bits | Field | Access | Meaning |");
            let _ = writeln!(s, "|---|---|---|---|");
            let mut fields: Vec<&Field> = r.fields.iter().collect();
            fields.sort_by_key(|f| std::cmp::Reverse(f.lsb));
            for f in fields {
                let bits = if f.width == 1 {
                    format!("{}", f.lsb)
                } else {
                    format!("{}..{}", f.lsb + f.width - 1, f.lsb)
                };
                let _ = writeln!(s, "| {} | {} | {} | {} |", bits, f.name, f.access.label(), f.doc);
            }
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const REG: Register = Register::new(
        0,
        "T",
        "test",
        &[
            Field::new("A", 7, 1, Access::RW, ""),
            Field::new("B", 4, 3, Access::W1C, ""),
            Field::new("C", 2, 2, Access::R, ""),
            Field::new("D", 0, 1, Access::W, ""),
        ],
    );

    #[test]
    fn apply_write_follows_access_kinds() {
        // old = 1_111_11_0 0 (A=1, B=7, C=3). Write 0_010_00_1_1:
        // A (RW) <- 0; B (W1C) clears bit 5 only -> 101; C (R) stays 11; D (W) not stored.
        let old = 0b1111_1100;
        assert_eq!(REG.apply_write(old, 0b0010_0011), 0b0101_1100);
        assert_eq!(REG.readable_mask(), 0b1111_1100);
        // the masks by hand: R = C (bits 3..2), W = D (bit 0), RW = A (bit 7), W1C = B (6..4)
        assert_eq!(
            [Access::R, Access::W, Access::RW, Access::W1C].map(|a| REG.mask(a)),
            [0b0000_1100, 0b0000_0001, 0b1000_0000, 0b0111_0000]
        );
    }

    #[test]
    fn field_get_put() {
        let b = REG.field("B").unwrap();
        assert_eq!(b.mask(), 0b0111_0000);
        assert_eq!(b.get(0b1101_0000), 0b101);
        assert_eq!(b.put(0xFF, 0b010), 0b1010_1111);
    }

    #[test]
    fn validate_catches_overlap() {
        const BAD: RegisterBlock = RegisterBlock {
            device: "bad",
            title: "bad",
            registers: &[Register::new(
                0,
                "X",
                "",
                &[Field::new("A", 0, 2, Access::RW, ""), Field::new("B", 1, 1, Access::RW, "")],
            )],
        };
        assert!(BAD.validate().is_err());
    }

    #[test]
    fn validate_catches_a_value_too_wide_for_its_field() {
        const BAD: RegisterBlock = RegisterBlock {
            device: "bad",
            title: "bad",
            registers: &[Register::new(
                0,
                "X",
                "",
                &[Field::new("A", 0, 2, Access::RW, "")
                    .with_values(&[FieldValue { name: "FOUR", value: 4 }])],
            )],
        };
        let err = BAD.validate().unwrap_err();
        assert!(err.contains("bad.X.A.FOUR"), "{err}");
    }
}
