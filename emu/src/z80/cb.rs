//! CB-prefixed instructions (rotates, shifts, BIT, RES, SET) and their DDCB/FDCB forms.
//!
//! `CB op`: x = 0 `rot[y] r[z]`, x = 1 `BIT y,r[z]`, x = 2 `RES y,r[z]`, x = 3 `SET y,r[z]`.
//! Timing: register 4,4 = 8; BIT y,(HL) 4,4,4 = 12; others on (HL) 4,4,4,3 = 15.
//!
//! `DD CB d op`: the displacement and the opcode are memory reads, not M1 cycles (R counts
//! only DD and CB). 4,4,3,5,4 = 20 for BIT, 4,4,3,5,4,3 = 23 for the rest. With z != 6 the
//! result is also copied to register r[z] (the real B C D E H L A): the undocumented
//! `RLC (IX+d),B` forms. BIT takes Y and X from the high byte of IX+d (WZ).

use super::{HL, Z80};
use crate::bus::Bus;

impl Z80 {
    pub(super) fn exec_cb<B: Bus>(&mut self, bus: &mut B) {
        let op = self.m1(bus);
        // One arm per opcode, the decoder below specialised to it (see `exec`).
        macro_rules! dispatch {
            ($($n:literal)*) => {
                match op {
                    $($n => self.exec_cb_decoded(bus, $n),)*
                }
            };
        }
        dispatch!(0 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 80 81 82 83 84 85 86 87 88 89 90 91 92 93 94 95 96 97 98 99 100 101 102 103 104 105 106 107 108 109 110 111 112 113 114 115 116 117 118 119 120 121 122 123 124 125 126 127 128 129 130 131 132 133 134 135 136 137 138 139 140 141 142 143 144 145 146 147 148 149 150 151 152 153 154 155 156 157 158 159 160 161 162 163 164 165 166 167 168 169 170 171 172 173 174 175 176 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205 206 207 208 209 210 211 212 213 214 215 216 217 218 219 220 221 222 223 224 225 226 227 228 229 230 231 232 233 234 235 236 237 238 239 240 241 242 243 244 245 246 247 248 249 250 251 252 253 254 255)
    }

    #[inline(always)]
    fn exec_cb_decoded<B: Bus>(&mut self, bus: &mut B, op: u8) {
        let x = op >> 6;
        let y = (op >> 3) & 7;
        let z = op & 7;
        if z == 6 {
            let addr = self.regs.hl();
            let v = self.rd(bus, addr);
            self.idle(1);
            if x == 1 {
                let wz_hi = (self.regs.wz >> 8) as u8;
                self.bit(y, v, wz_hi);
            } else {
                let r = self.cb_op(x, y, v);
                self.wr(bus, addr, r);
            }
        } else {
            let v = self.reg::<HL>(z);
            if x == 1 {
                self.bit(y, v, v);
            } else {
                let r = self.cb_op(x, y, v);
                self.set_reg::<HL>(z, r);
            }
        }
    }

    pub(super) fn exec_ddcb<B: Bus>(&mut self, bus: &mut B, idx: u8) {
        let d = self.imm(bus) as i8;
        let op = self.imm(bus);
        self.idle(2);
        let base = if idx == super::IX { self.regs.ix } else { self.regs.iy };
        let addr = base.wrapping_add(d as u16);
        self.regs.wz = addr;
        let x = op >> 6;
        let y = (op >> 3) & 7;
        let z = op & 7;
        let v = self.rd(bus, addr);
        self.idle(1);
        if x == 1 {
            self.bit(y, v, (addr >> 8) as u8);
        } else {
            let r = self.cb_op(x, y, v);
            self.wr(bus, addr, r);
            if z != 6 {
                self.set_reg::<HL>(z, r);
            }
        }
    }

    /// x = 0 rotate/shift, 2 RES, 3 SET (BIT is handled by the caller).
    #[inline(always)]
    fn cb_op(&mut self, x: u8, y: u8, v: u8) -> u8 {
        match x {
            0 => self.rot(y, v),
            2 => v & !(1 << y),
            _ => v | (1 << y),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bus::FlatRam;
    use crate::z80::flags::CF;

    #[test]
    fn sll_shifts_in_a_one() {
        let mut ram = FlatRam::default();
        ram.load(0, &[0xCB, 0x37]); // SLL A
        let mut cpu = Z80::new();
        cpu.regs.a = 0x81;
        assert_eq!(cpu.step(&mut ram), 8);
        assert_eq!(cpu.regs.a, 0x03);
        assert_eq!(cpu.regs.f & CF, CF);
    }
}
