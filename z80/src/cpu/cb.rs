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
    #[inline(always)]
    pub(super) fn exec_cb<B: Bus>(&mut self, bus: &mut B) {
        let op = self.m1(bus);
        per_opcode!(op, |n| self.exec_cb_decoded(bus, n))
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
    use crate::flags::CF;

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
