//! The unprefixed instructions, and the same with a DD/FD prefix (`IDX` = IX or IY).
//!
//! Decoding follows the octal fields of the opcode (`x = op >> 6`, `y = (op >> 3) & 7`,
//! `z = op & 7`, `p = y >> 1`, `q = y & 1`) and the tables
//! `r[] = B C D E H L (HL) A`, `rp[] = BC DE HL SP`, `rp2[] = BC DE HL AF`,
//! `cc[] = NZ Z NC C PO PE P M`, `alu[] = ADD ADC SUB SBC AND XOR OR CP`
//! (Cristian Dinu, "Decoding Z80 opcodes"). With a prefix, H, L and HL read IXH, IXL and IX
//! (or the IY parts), and (HL) becomes (IX+d) — where an instruction has both (IX+d) and H or
//! L, the H or L is the real one.
//!
//! T-states are given as the machine cycles of the Zilog manual, e.g. `4,3,3` = M1 + two
//! memory reads; a prefix adds one 4 T M1 in front.

use super::flags::*;
use super::{HL, IX, Z80};
use crate::bus::Bus;

impl Z80 {
    /// Register `r` of the `r[]` table (not 6); with a prefix, 4 and 5 are the index halves.
    #[inline(always)]
    pub(super) fn reg<const IDX: u8>(&self, r: u8) -> u8 {
        match r {
            0 => self.regs.b,
            1 => self.regs.c,
            2 => self.regs.d,
            3 => self.regs.e,
            4 => (self.idx_reg::<IDX>() >> 8) as u8,
            5 => self.idx_reg::<IDX>() as u8,
            _ => self.regs.a,
        }
    }

    #[inline(always)]
    pub(super) fn set_reg<const IDX: u8>(&mut self, r: u8, v: u8) {
        match r {
            0 => self.regs.b = v,
            1 => self.regs.c = v,
            2 => self.regs.d = v,
            3 => self.regs.e = v,
            4 => {
                let w = self.idx_reg::<IDX>();
                self.set_idx_reg::<IDX>((w & 0x00FF) | ((v as u16) << 8));
            }
            5 => {
                let w = self.idx_reg::<IDX>();
                self.set_idx_reg::<IDX>((w & 0xFF00) | v as u16);
            }
            _ => self.regs.a = v,
        }
    }

    /// HL, IX or IY.
    #[inline(always)]
    pub(super) fn idx_reg<const IDX: u8>(&self) -> u16 {
        match IDX {
            HL => self.regs.hl(),
            IX => self.regs.ix,
            _ => self.regs.iy,
        }
    }

    #[inline(always)]
    pub(super) fn set_idx_reg<const IDX: u8>(&mut self, v: u16) {
        match IDX {
            HL => self.regs.set_hl(v),
            IX => self.regs.ix = v,
            _ => self.regs.iy = v,
        }
    }

    /// `rp[p]`: BC DE HL/IX/IY SP.
    #[inline(always)]
    pub(super) fn rp<const IDX: u8>(&self, p: u8) -> u16 {
        match p {
            0 => self.regs.bc(),
            1 => self.regs.de(),
            2 => self.idx_reg::<IDX>(),
            _ => self.regs.sp,
        }
    }

    #[inline(always)]
    pub(super) fn set_rp<const IDX: u8>(&mut self, p: u8, v: u16) {
        match p {
            0 => self.regs.set_bc(v),
            1 => self.regs.set_de(v),
            2 => self.set_idx_reg::<IDX>(v),
            _ => self.regs.sp = v,
        }
    }

    /// `cc[y]`: NZ Z NC C PO PE P M.
    #[inline(always)]
    fn cond(&self, y: u8) -> bool {
        let f = self.regs.f;
        let flag = match y >> 1 {
            0 => f & ZF,
            1 => f & CF,
            2 => f & PF,
            _ => f & SF,
        };
        (flag != 0) == (y & 1 != 0)
    }

    /// The address of the memory operand `(HL)`, or `(IX+d)`: the displacement read costs
    /// 3 T plus 5 internal, and WZ latches IX+d.
    #[inline(always)]
    fn mem_operand<const IDX: u8, B: Bus>(&mut self, bus: &mut B) -> u16 {
        if IDX == HL {
            self.regs.hl()
        } else {
            let d = self.imm(bus) as i8;
            self.idle(5);
            let addr = self.idx_reg::<IDX>().wrapping_add(d as u16);
            self.regs.wz = addr;
            addr
        }
    }

    /// Runs the unprefixed opcode `op` (already fetched).
    ///
    /// One arm per opcode, each the field decoder below specialised to its constant opcode:
    /// the compiler folds the x/y/z/p/q decode away, so dispatch is a single jump table.
    /// Used after DD/FD; the unprefixed opcodes go through `dispatch`'s own table.
    #[inline(always)]
    pub(super) fn exec<const IDX: u8, B: Bus>(&mut self, bus: &mut B, op: u8) {
        per_opcode!(op, |n| self.exec_decoded::<IDX, B>(bus, n))
    }

    /// The decoder: the opcode's fields pick the instruction group.
    #[inline(always)]
    pub(super) fn exec_decoded<const IDX: u8, B: Bus>(&mut self, bus: &mut B, op: u8) {
        let y = (op >> 3) & 7;
        let z = op & 7;
        let p = y >> 1;
        let q = y & 1;
        match op >> 6 {
            0 => self.exec_x0::<IDX, B>(bus, y, z, p, q),
            1 => {
                // LD r,r' 4 | LD r,(HL) 4,3 | LD (HL),r 4,3 | HALT 4 | (IX+d): 4,4,3,5,3
                if op == 0x76 {
                    self.regs.halted = true;
                } else if z == 6 {
                    let addr = self.mem_operand::<IDX, B>(bus);
                    let v = self.rd(bus, addr);
                    self.set_reg::<HL>(y, v);
                } else if y == 6 {
                    let addr = self.mem_operand::<IDX, B>(bus);
                    let v = self.reg::<HL>(z);
                    self.wr(bus, addr, v);
                } else {
                    let v = self.reg::<IDX>(z);
                    self.set_reg::<IDX>(y, v);
                }
            }
            2 => {
                // alu[y] r 4 | alu[y] (HL) 4,3 | (IX+d) 4,4,3,5,3
                let v = if z == 6 {
                    let addr = self.mem_operand::<IDX, B>(bus);
                    self.rd(bus, addr)
                } else {
                    self.reg::<IDX>(z)
                };
                self.alu(y, v);
            }
            _ => self.exec_x3::<IDX, B>(bus, y, z, p, q),
        }
    }

    #[inline(always)]
    fn exec_x0<const IDX: u8, B: Bus>(&mut self, bus: &mut B, y: u8, z: u8, p: u8, q: u8) {
        match z {
            0 => match y {
                0 => {} // NOP 4
                1 => {
                    // EX AF,AF' 4
                    let af = self.regs.af();
                    self.regs.set_af(self.regs.af_);
                    self.regs.af_ = af;
                }
                2 => {
                    // DJNZ d: 5,3 (+5 when the jump is taken) = 13/8
                    self.idle(1);
                    let d = self.imm(bus) as i8;
                    self.regs.b = self.regs.b.wrapping_sub(1);
                    if self.regs.b != 0 {
                        self.jump_relative(d);
                    }
                }
                3 => {
                    // JR d: 4,3,5 = 12
                    let d = self.imm(bus) as i8;
                    self.jump_relative(d);
                }
                _ => {
                    // JR cc,d: 4,3 (+5) = 12/7; cc limited to NZ Z NC C
                    let d = self.imm(bus) as i8;
                    if self.cond(y - 4) {
                        self.jump_relative(d);
                    }
                }
            },
            1 => {
                if q == 0 {
                    // LD rp,nn: 4,3,3 = 10
                    let v = self.imm16(bus);
                    self.set_rp::<IDX>(p, v);
                } else {
                    // ADD HL,rp: 4,4,3 = 11 (internal)
                    self.idle(7);
                    let a = self.idx_reg::<IDX>();
                    let v = self.rp::<IDX>(p);
                    let r = self.add16(a, v);
                    self.set_idx_reg::<IDX>(r);
                }
            }
            2 => self.exec_x0_z2::<IDX, B>(bus, p, q),
            3 => {
                // INC rp / DEC rp: 6
                self.idle(2);
                let v = self.rp::<IDX>(p);
                let v = if q == 0 { v.wrapping_add(1) } else { v.wrapping_sub(1) };
                self.set_rp::<IDX>(p, v);
            }
            4 | 5 => {
                // INC r / DEC r: 4 | (HL): 4,4,3 = 11 | (IX+d): 4,4,3,5,4,3 = 23
                if y == 6 {
                    let addr = self.mem_operand::<IDX, B>(bus);
                    let v = self.rd(bus, addr);
                    self.idle(1);
                    let r = if z == 4 { self.inc8(v) } else { self.dec8(v) };
                    self.wr(bus, addr, r);
                } else {
                    let v = self.reg::<IDX>(y);
                    let r = if z == 4 { self.inc8(v) } else { self.dec8(v) };
                    self.set_reg::<IDX>(y, r);
                }
            }
            6 => {
                // LD r,n: 4,3 = 7 | LD (HL),n: 4,3,3 = 10 | LD (IX+d),n: 4,4,3,5,3 = 19
                // (d, n, 2 internal, write)
                if y == 6 {
                    let addr = if IDX == HL {
                        self.regs.hl()
                    } else {
                        let d = self.imm(bus) as i8;
                        let addr = self.idx_reg::<IDX>().wrapping_add(d as u16);
                        self.regs.wz = addr;
                        addr
                    };
                    let n = self.imm(bus);
                    if IDX != HL {
                        self.idle(2);
                    }
                    self.wr(bus, addr, n);
                } else {
                    let n = self.imm(bus);
                    self.set_reg::<IDX>(y, n);
                }
            }
            _ => match y {
                0..=3 => self.rot_a(y), // RLCA RRCA RLA RRA: 4
                4 => self.daa(),
                5 => self.cpl(),
                6 => self.scf(),
                _ => self.ccf(),
            },
        }
    }

    /// Indirect loads of x = 0, z = 2.
    #[inline(always)]
    fn exec_x0_z2<const IDX: u8, B: Bus>(&mut self, bus: &mut B, p: u8, q: u8) {
        match (q, p) {
            (0, 0 | 1) => {
                // LD (BC),A / LD (DE),A: 4,3 = 7. WZ = (rr + 1) & FFh | A << 8
                let addr = if p == 0 { self.regs.bc() } else { self.regs.de() };
                let a = self.regs.a;
                self.wr(bus, addr, a);
                self.regs.wz = ((addr.wrapping_add(1)) & 0x00FF) | ((a as u16) << 8);
            }
            (0, 2) => {
                // LD (nn),HL: 4,3,3,3,3 = 16. WZ = nn + 1
                let addr = self.imm16(bus);
                let v = self.idx_reg::<IDX>();
                self.wr(bus, addr, v as u8);
                self.wr(bus, addr.wrapping_add(1), (v >> 8) as u8);
                self.regs.wz = addr.wrapping_add(1);
            }
            (0, _) => {
                // LD (nn),A: 4,3,3,3 = 13. WZ = (nn + 1) & FFh | A << 8
                let addr = self.imm16(bus);
                let a = self.regs.a;
                self.wr(bus, addr, a);
                self.regs.wz = (addr.wrapping_add(1) & 0x00FF) | ((a as u16) << 8);
            }
            (_, 0 | 1) => {
                // LD A,(BC) / LD A,(DE): 4,3 = 7. WZ = rr + 1
                let addr = if p == 0 { self.regs.bc() } else { self.regs.de() };
                self.regs.a = self.rd(bus, addr);
                self.regs.wz = addr.wrapping_add(1);
            }
            (_, 2) => {
                // LD HL,(nn): 4,3,3,3,3 = 16. WZ = nn + 1
                let addr = self.imm16(bus);
                let lo = self.rd(bus, addr);
                let hi = self.rd(bus, addr.wrapping_add(1));
                self.set_idx_reg::<IDX>(u16::from_le_bytes([lo, hi]));
                self.regs.wz = addr.wrapping_add(1);
            }
            _ => {
                // LD A,(nn): 4,3,3,3 = 13. WZ = nn + 1
                let addr = self.imm16(bus);
                self.regs.a = self.rd(bus, addr);
                self.regs.wz = addr.wrapping_add(1);
            }
        }
    }

    #[inline(always)]
    fn jump_relative(&mut self, d: i8) {
        self.idle(5);
        let target = self.regs.pc.wrapping_add(d as u16);
        self.regs.pc = target;
        self.regs.wz = target;
    }

    #[inline(always)]
    fn exec_x3<const IDX: u8, B: Bus>(&mut self, bus: &mut B, y: u8, z: u8, p: u8, q: u8) {
        match z {
            0 => {
                // RET cc: 5 (+3,3) = 11/5
                self.idle(1);
                if self.cond(y) {
                    let target = self.pop16(bus);
                    self.regs.pc = target;
                    self.regs.wz = target;
                }
            }
            1 => {
                if q == 0 {
                    // POP rp2: 4,3,3 = 10. POP AF writes F but not Q.
                    let v = self.pop16(bus);
                    match p {
                        0 => self.regs.set_bc(v),
                        1 => self.regs.set_de(v),
                        2 => self.set_idx_reg::<IDX>(v),
                        _ => self.regs.set_af(v),
                    }
                } else {
                    match p {
                        0 => {
                            // RET: 4,3,3 = 10
                            let target = self.pop16(bus);
                            self.regs.pc = target;
                            self.regs.wz = target;
                        }
                        1 => {
                            // EXX: 4
                            let r = &mut self.regs;
                            let (bc, de, hl) = (r.bc(), r.de(), r.hl());
                            r.set_bc(r.bc_);
                            r.set_de(r.de_);
                            r.set_hl(r.hl_);
                            r.bc_ = bc;
                            r.de_ = de;
                            r.hl_ = hl;
                        }
                        // JP (HL): 4 — PC = HL, WZ untouched.
                        2 => self.regs.pc = self.idx_reg::<IDX>(),
                        _ => {
                            // LD SP,HL: 6
                            self.idle(2);
                            self.regs.sp = self.idx_reg::<IDX>();
                        }
                    }
                }
            }
            2 => {
                // JP cc,nn: 4,3,3 = 10 taken or not. WZ = nn.
                let target = self.imm16(bus);
                self.regs.wz = target;
                if self.cond(y) {
                    self.regs.pc = target;
                }
            }
            3 => self.exec_x3_z3::<IDX, B>(bus, y),
            4 => {
                // CALL cc,nn: 4,3,3 = 10 | taken: 4,3,4,3,3 = 17
                let target = self.imm16(bus);
                self.regs.wz = target;
                if self.cond(y) {
                    self.idle(1);
                    self.push16(bus, self.regs.pc);
                    self.regs.pc = target;
                }
            }
            5 => {
                if q == 0 {
                    // PUSH rp2: 5,3,3 = 11
                    self.idle(1);
                    let v = match p {
                        0 => self.regs.bc(),
                        1 => self.regs.de(),
                        2 => self.idx_reg::<IDX>(),
                        _ => self.regs.af(),
                    };
                    self.push16(bus, v);
                } else {
                    // CALL nn: 4,3,4,3,3 = 17 (p = 0; the prefixes p = 1..3 never reach here)
                    let target = self.imm16(bus);
                    self.regs.wz = target;
                    self.idle(1);
                    self.push16(bus, self.regs.pc);
                    self.regs.pc = target;
                }
            }
            6 => {
                // alu[y] n: 4,3 = 7
                let n = self.imm(bus);
                self.alu(y, n);
            }
            _ => {
                // RST y*8: 5,3,3 = 11
                self.idle(1);
                self.push16(bus, self.regs.pc);
                let target = (y as u16) << 3;
                self.regs.pc = target;
                self.regs.wz = target;
            }
        }
    }

    #[inline(always)]
    fn exec_x3_z3<const IDX: u8, B: Bus>(&mut self, bus: &mut B, y: u8) {
        match y {
            0 => {
                // JP nn: 4,3,3 = 10
                let target = self.imm16(bus);
                self.regs.pc = target;
                self.regs.wz = target;
            }
            // CB is dispatched before `exec`; a CB reaching here cannot happen. Treat as NOP.
            1 => {}
            2 => {
                // OUT (n),A: 4,3,4 = 11. Port A << 8 | n. WZ = (n + 1) & FFh | A << 8
                let n = self.imm(bus);
                let a = self.regs.a;
                let port = u16::from_be_bytes([a, n]);
                self.io_wr(bus, port, a);
                self.regs.wz = u16::from_be_bytes([a, n.wrapping_add(1)]);
            }
            3 => {
                // IN A,(n): 4,3,4 = 11. Port A << 8 | n; flags untouched. WZ = port + 1
                let n = self.imm(bus);
                let port = u16::from_be_bytes([self.regs.a, n]);
                self.regs.a = self.io_rd(bus, port);
                self.regs.wz = port.wrapping_add(1);
            }
            4 => {
                // EX (SP),HL: 4,3,4,3,5 = 19 (read lo, read hi, 1, write hi, write lo, 2)
                let sp = self.regs.sp;
                let lo = self.rd(bus, sp);
                let hi = self.rd(bus, sp.wrapping_add(1));
                self.idle(1);
                let v = self.idx_reg::<IDX>();
                self.wr(bus, sp.wrapping_add(1), (v >> 8) as u8);
                self.wr(bus, sp, v as u8);
                self.idle(2);
                let new = u16::from_le_bytes([lo, hi]);
                self.set_idx_reg::<IDX>(new);
                self.regs.wz = new;
            }
            5 => {
                // EX DE,HL: 4 — always the real HL, even after a prefix.
                let de = self.regs.de();
                let hl = self.regs.hl();
                self.regs.set_de(hl);
                self.regs.set_hl(de);
            }
            6 => {
                // DI: 4
                self.regs.iff1 = false;
                self.regs.iff2 = false;
            }
            _ => {
                // EI: 4; interrupts are held off until after the next instruction.
                self.regs.iff1 = true;
                self.regs.iff2 = true;
                self.regs.ei = true;
            }
        }
    }
}
