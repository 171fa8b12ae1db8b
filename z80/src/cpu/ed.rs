//! ED-prefixed instructions.
//!
//! x = 1: `IN r,(C)` `OUT (C),r` `SBC/ADC HL,rp` `LD (nn),rp` `LD rp,(nn)` `NEG` `RETN/RETI`
//! `IM` `LD I,A` `LD R,A` `LD A,I` `LD A,R` `RRD` `RLD`, with the undocumented mirrors
//! (NEG at ED 4C/54/5C/64/6C/74/7C, RETN at ED 55/5D/65/6D/75/7D, IM at ED 4E/66/6E/76/7E,
//! `IN (C)` = ED 70 sets flags only, `OUT (C),0` = ED 71 writes 0 on NMOS).
//! x = 2, z <= 3, y >= 4: the block instructions. Everything else is an 8 T no-op.
//! ED instructions ignore a DD/FD prefix: HL is always HL here.

use super::flags::*;
use super::{HL, Z80};
use crate::bus::Bus;

impl Z80 {
    #[inline(always)]
    pub(super) fn exec_ed<B: Bus>(&mut self, bus: &mut B) {
        let op = self.m1(bus);
        per_opcode!(op, |n| self.exec_ed_decoded(bus, n))
    }

    #[inline(always)]
    fn exec_ed_decoded<B: Bus>(&mut self, bus: &mut B, op: u8) {
        let x = op >> 6;
        let y = (op >> 3) & 7;
        let z = op & 7;
        let p = y >> 1;
        let q = y & 1;
        match x {
            1 => match z {
                0 => {
                    // IN r,(C): 4,4,4 = 12. S Z Y X P from the byte, H N cleared, C kept.
                    let bc = self.regs.bc();
                    let v = self.io_rd(bus, bc);
                    self.regs.wz = bc.wrapping_add(1);
                    self.set_f((self.regs.f & CF) | SZXYP[v as usize]);
                    if y != 6 {
                        self.set_reg::<HL>(y, v);
                    }
                }
                1 => {
                    // OUT (C),r: 4,4,4 = 12; y = 6 writes 0 (NMOS).
                    let bc = self.regs.bc();
                    let v = if y == 6 { 0 } else { self.reg::<HL>(y) };
                    self.io_wr(bus, bc, v);
                    self.regs.wz = bc.wrapping_add(1);
                }
                2 => {
                    // SBC HL,rp / ADC HL,rp: 4,4,4,3 = 15
                    self.idle(7);
                    let hl = self.regs.hl();
                    let v = self.rp::<HL>(p);
                    let r = if q == 0 { self.sbc16(hl, v) } else { self.adc16(hl, v) };
                    self.regs.set_hl(r);
                }
                3 => {
                    // LD (nn),rp / LD rp,(nn): 4,4,3,3,3,3 = 20. WZ = nn + 1
                    let addr = self.imm16(bus);
                    if q == 0 {
                        let v = self.rp::<HL>(p);
                        self.wr(bus, addr, v as u8);
                        self.wr(bus, addr.wrapping_add(1), (v >> 8) as u8);
                    } else {
                        let lo = self.rd(bus, addr);
                        let hi = self.rd(bus, addr.wrapping_add(1));
                        self.set_rp::<HL>(p, u16::from_le_bytes([lo, hi]));
                    }
                    self.regs.wz = addr.wrapping_add(1);
                }
                4 => {
                    // NEG: 4,4 = 8
                    let a = self.regs.a;
                    self.regs.a = self.sub8(0, a, 0);
                }
                5 => {
                    // RETN / RETI: 4,4,3,3 = 14. Both copy IFF2 to IFF1, after the CPU has
                    // sampled /INT for the next instruction: when that sets IFF1 from 0 to 1
                    // no maskable interrupt is taken right after, as after EI (see mod.rs).
                    let target = self.pop16(bus);
                    self.regs.pc = target;
                    self.regs.wz = target;
                    self.regs.reti_delay = !self.regs.iff1 && self.regs.iff2;
                    self.regs.iff1 = self.regs.iff2;
                }
                6 => {
                    // IM 0/0/1/2/0/0/1/2: 4,4 = 8
                    self.regs.im = [0, 0, 1, 2, 0, 0, 1, 2][y as usize];
                }
                _ => self.exec_ed_z7(bus, y),
            },
            2 if z <= 3 && y >= 4 => self.exec_block(bus, y, z),
            _ => {} // 8 T no-op
        }
    }

    #[inline(always)]
    fn exec_ed_z7<B: Bus>(&mut self, bus: &mut B, y: u8) {
        match y {
            0 => {
                // LD I,A: 4,5 = 9
                self.idle(1);
                self.regs.i = self.regs.a;
            }
            1 => {
                // LD R,A: 4,5 = 9 (all eight bits)
                self.idle(1);
                self.regs.r = self.regs.a;
            }
            2 | 3 => {
                // LD A,I / LD A,R: 4,5 = 9. P/V = IFF2.
                self.idle(1);
                let v = if y == 2 { self.regs.i } else { self.regs.r };
                self.regs.a = v;
                let pv = if self.regs.iff2 { PF } else { 0 };
                self.set_f((self.regs.f & CF) | SZXY[v as usize] | pv);
                self.regs.p = true;
            }
            4 | 5 => {
                // RRD / RLD: 4,4,3,4,3 = 18 (read, 4 internal, write). WZ = HL + 1
                let hl = self.regs.hl();
                let m = self.rd(bus, hl);
                self.idle(4);
                let a = self.regs.a;
                let (new_m, new_a) = if y == 4 {
                    ((a << 4) | (m >> 4), (a & 0xF0) | (m & 0x0F))
                } else {
                    ((m << 4) | (a & 0x0F), (a & 0xF0) | (m >> 4))
                };
                self.wr(bus, hl, new_m);
                self.regs.a = new_a;
                self.regs.wz = hl.wrapping_add(1);
                self.set_f((self.regs.f & CF) | SZXYP[new_a as usize]);
            }
            _ => {} // ED 77, ED 7F: 8 T no-ops
        }
    }

    /// LDI LDD LDIR LDDR, CPI CPD CPIR CPDR, INI IND INIR INDR, OUTI OUTD OTIR OTDR.
    ///
    /// Timing: LDx 4,4,3,5 = 16; CPx 4,4,3,5 = 16; INx 4,5,4,3 = 16; OUTx 4,5,3,4 = 16;
    /// a repeating form that goes round again adds 5 internal T-states (21) and sets PC back
    /// to the instruction.
    #[inline(always)]
    fn exec_block<B: Bus>(&mut self, bus: &mut B, y: u8, z: u8) {
        let decrement = y & 1 != 0;
        let repeat = y >= 6;
        let step = |v: u16| if decrement { v.wrapping_sub(1) } else { v.wrapping_add(1) };
        match z {
            0 => {
                // LDI/LDD: (DE) <- (HL). P/V = BC != 0; Y = bit 1 and X = bit 3 of A + byte.
                let hl = self.regs.hl();
                let de = self.regs.de();
                let v = self.rd(bus, hl);
                self.wr(bus, de, v);
                self.idle(2);
                self.regs.set_hl(step(hl));
                self.regs.set_de(step(de));
                let bc = self.regs.bc().wrapping_sub(1);
                self.regs.set_bc(bc);
                let n = self.regs.a.wrapping_add(v);
                let pv = if bc != 0 { PF } else { 0 };
                let mut f = (self.regs.f & (SF | ZF | CF)) | (n & XF) | ((n << 4) & YF) | pv;
                if repeat && bc != 0 {
                    f = self.repeat_block(f);
                }
                self.set_f(f);
            }
            1 => {
                // CPI/CPD: compare A with (HL). Y = bit 1 and X = bit 3 of A - byte - H.
                let hl = self.regs.hl();
                let v = self.rd(bus, hl);
                self.idle(5);
                self.regs.set_hl(step(hl));
                self.regs.wz = step(self.regs.wz);
                let bc = self.regs.bc().wrapping_sub(1);
                self.regs.set_bc(bc);
                let a = self.regs.a;
                let r = a.wrapping_sub(v);
                let h = (a ^ v ^ r) & HF;
                let n = r.wrapping_sub(if h != 0 { 1 } else { 0 });
                let pv = if bc != 0 { PF } else { 0 };
                let mut f = (self.regs.f & CF)
                    | (SZXY[r as usize] & (SF | ZF))
                    | h
                    | (n & XF)
                    | ((n << 4) & YF)
                    | pv
                    | NF;
                if repeat && bc != 0 && r != 0 {
                    f = self.repeat_block(f);
                }
                self.set_f(f);
            }
            2 => {
                // INI/IND: (HL) <- port (BC), B - 1. WZ = BC +/- 1 (before B - 1).
                self.idle(1);
                let bc = self.regs.bc();
                self.regs.wz = step(bc);
                let v = self.io_rd(bus, bc);
                let b = self.regs.b.wrapping_sub(1);
                self.regs.b = b;
                let hl = self.regs.hl();
                self.wr(bus, hl, v);
                self.regs.set_hl(step(hl));
                let c = if decrement {
                    self.regs.c.wrapping_sub(1)
                } else {
                    self.regs.c.wrapping_add(1)
                };
                let k = v as u16 + c as u16;
                let mut f = self.io_block_flags(v, k, b);
                if repeat && b != 0 {
                    f = self.repeat_io_block(f, v, k, b);
                }
                self.set_f(f);
            }
            _ => {
                // OUTI/OUTD: port (BC) <- (HL), after B - 1. WZ = BC +/- 1 (after B - 1).
                self.idle(1);
                let hl = self.regs.hl();
                let v = self.rd(bus, hl);
                let b = self.regs.b.wrapping_sub(1);
                self.regs.b = b;
                let bc = self.regs.bc();
                self.io_wr(bus, bc, v);
                self.regs.wz = step(bc);
                let hl = step(hl);
                self.regs.set_hl(hl);
                let k = v as u16 + (hl as u8) as u16;
                let mut f = self.io_block_flags(v, k, b);
                if repeat && b != 0 {
                    f = self.repeat_io_block(f, v, k, b);
                }
                self.set_f(f);
            }
        }
    }

    /// Flags of INI/IND/OUTI/OUTD: S Z Y X from B; N = bit 7 of the byte; H = C = k > 255;
    /// P = parity of (k & 7) ^ B (Sean Young, section 4.3).
    #[inline(always)]
    fn io_block_flags(&self, v: u8, k: u16, b: u8) -> u8 {
        let hc = if k > 0xFF { HF | CF } else { 0 };
        SZXY[b as usize] | ((v >> 6) & NF) | hc | parity((k as u8 & 7) ^ b)
    }

    /// A repeating LDxR/CPxR going round again: 5 more T-states, PC back to the
    /// instruction, WZ = PC + 1, and Y/X taken from the high byte of PC.
    #[inline(always)]
    fn repeat_block(&mut self, f: u8) -> u8 {
        self.idle(5);
        let pc = self.regs.pc.wrapping_sub(2);
        self.regs.pc = pc;
        self.regs.wz = pc.wrapping_add(1);
        (f & !XYF) | ((pc >> 8) as u8 & XYF)
    }

    /// A repeating INxR/OTxR going round again: 5 more T-states, PC back, WZ = PC + 1, and H and P/V
    /// recomputed as the real chip's extra cycles leave them (David Banks and others, 2018:
    /// the flags of the interrupted instruction).
    #[inline(always)]
    fn repeat_io_block(&mut self, f: u8, v: u8, k: u16, b: u8) -> u8 {
        self.idle(5);
        let pc = self.regs.pc.wrapping_sub(2);
        self.regs.pc = pc;
        self.regs.wz = pc.wrapping_add(1);
        let mut f = (f & !(XYF | HF | PF)) | ((pc >> 8) as u8 & XYF);
        let carry = k > 0xFF;
        let p_base = (k as u8 & 7) ^ b;
        let adj = if carry {
            if v & 0x80 != 0 {
                if b & 0x0F == 0 {
                    f |= HF;
                }
                b.wrapping_sub(1)
            } else {
                if b & 0x0F == 0x0F {
                    f |= HF;
                }
                b.wrapping_add(1)
            }
        } else {
            b
        };
        let pv_src = if carry { p_base ^ (adj & 7) } else { p_base ^ (b & 7) };
        f |= parity(pv_src);
        f
    }
}
