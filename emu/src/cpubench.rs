//! robo80's Z80 core against iz80 0.5.1: the benchmark programs, a runner for each core and
//! a plain table of instructions per second, emulated MHz and the ratio.
//!
//! Used by `cargo bench -p robo80-emu --bench cpu` and `tests/kat_bench_programs.rs` (both
//! include this file), and from the library with the `iz80` feature (`robo80 bench cpu`).
//!
//! Five small programs in the spirit of ZEXDOC's instruction mix: each exercises one kind of
//! work, ends in HALT and leaves a result that is checked (so a fast but wrong core does not
//! win). Assembled with pasmo from the listings beside them; all run from 0100h with SP = F000h.

use std::hint::black_box;
use std::time::{Duration, Instant};

// From the parent module: the crate root in the library (which re-exports them), or the
// bench's / test's root, which imports them from robo80_emu.
use super::{FlatRam, Z80};

pub struct Program {
    pub name: &'static str,
    pub code: &'static [u8],
    /// Data the program works on, put in memory before it runs.
    pub setup: fn(&mut [u8; 0x10000]),
    /// The result the program must leave in memory.
    pub check: fn(&[u8; 0x10000]) -> Result<(), String>,
}

/// What one run did, as the core counts it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Run {
    /// Instructions executed; a block instruction's passes count one each (as in both cores).
    pub instructions: u64,
    /// T-states by the core's own clock (iz80's is known to be wrong for DD/FD and JP cc).
    pub tstates: u64,
}

fn no_setup(_: &mut [u8; 0x10000]) {}

fn word(mem: &[u8; 0x10000], addr: usize) -> u16 {
    u16::from_le_bytes([mem[addr], mem[addr + 1]])
}

/// 16-bit arithmetic and logic: 20,000 passes of ADD HL / XOR / RLCA / ADC / SBC HL.
///
/// ```text
///         ld sp,0F000h
///         ld bc,20000
///         ld hl,0
///         ld de,1234h
/// loop1:  add hl,de / ld a,h / xor l / rlca / ld e,a / adc a,d / ld d,a / sbc hl,de
///         inc hl / dec bc / ld a,b / or c / jr nz,loop1
///         ld (0F000h),hl
///         halt
/// ```
const ARITH: &[u8] = &[
    0x31, 0x00, 0xF0, 0x01, 0x20, 0x4E, 0x21, 0x00, 0x00, 0x11, 0x34, 0x12, 0x19, 0x7C, 0xAD, 0x07,
    0x5F, 0x8A, 0x57, 0xED, 0x52, 0x23, 0x0B, 0x78, 0xB1, 0x20, 0xF1, 0x22, 0x00, 0xF0, 0x76,
];

/// Block moves and searches, 20 times: LDIR 4 KiB, LDDR 2 KiB, CPIR over 4 KiB (no match).
///
/// ```text
///         ld sp,0F000h
///         ld a,20
/// outer:  ld hl,2000h / ld de,4000h / ld bc,1000h / ldir
///         ld hl,4FFFh / ld de,3FFFh / ld bc,800h / lddr
///         ld hl,2000h / ld bc,1000h / push af / ld a,0FFh / cpir / pop af
///         dec a / jr nz,outer
///         halt
/// ```
const BLOCK: &[u8] = &[
    0x31, 0x00, 0xF0, 0x3E, 0x14, 0x21, 0x00, 0x20, 0x11, 0x00, 0x40, 0x01, 0x00, 0x10, 0xED, 0xB0,
    0x21, 0xFF, 0x4F, 0x11, 0xFF, 0x3F, 0x01, 0x00, 0x08, 0xED, 0xB8, 0x21, 0x00, 0x20, 0x01, 0x00,
    0x10, 0xF5, 0x3E, 0xFF, 0xED, 0xB1, 0xF1, 0x3D, 0x20, 0xDB, 0x76,
];

/// 2000h..2FFFh = i * 7 mod 255 (never FFh, so CPIR runs to the end).
fn block_setup(mem: &mut [u8; 0x10000]) {
    for i in 0..0x1000 {
        mem[0x2000 + i] = (i * 7 % 255) as u8;
    }
}

fn block_check(mem: &[u8; 0x10000]) -> Result<(), String> {
    // LDIR copied 2000h.. to 4000h..; LDDR then copied 47FFh..4000h down to 3FFFh..3800h.
    for i in 0..0x1000 {
        if mem[0x4000 + i] != (i * 7 % 255) as u8 {
            return Err(format!("block: (4000h + {i:#x}) wrong"));
        }
    }
    for i in 0..0x800 {
        if mem[0x3800 + i] != mem[0x4800 + i] {
            return Err(format!("block: (3800h + {i:#x}) wrong"));
        }
    }
    Ok(())
}

/// Sieve of Eratosthenes over 0..8191 in 4000h..5FFFh (1 = prime), twice.
///
/// ```text
///         ld sp,0F000h
///         ld a,2 / ld (count),a
/// rep:    ld hl,4000h / ld (hl),1 / ld de,4001h / ld bc,1FFFh / ldir
///         ld hl,2
/// iloop:  ld de,4000h / push hl / add hl,de / ld a,(hl) / pop hl / or a / jr z,next
///         ld b,h / ld c,l / push hl / add hl,hl
/// jloop:  ld a,h / cp 20h / jr nc,jdone
///         push hl / ld de,4000h / add hl,de / ld (hl),0 / pop hl / add hl,bc / jr jloop
/// jdone:  pop hl
/// next:   inc hl / ld a,h / cp 20h / jr c,iloop
///         ld hl,count / dec (hl) / jr nz,rep
///         halt
/// count:  db 0                                  ; 0144h
/// ```
const SIEVE: &[u8] = &[
    0x31, 0x00, 0xF0, 0x3E, 0x02, 0x32, 0x44, 0x01, 0x21, 0x00, 0x40, 0x36, 0x01, 0x11, 0x01, 0x40,
    0x01, 0xFF, 0x1F, 0xED, 0xB0, 0x21, 0x02, 0x00, 0x11, 0x00, 0x40, 0xE5, 0x19, 0x7E, 0xE1, 0xB7,
    0x28, 0x15, 0x44, 0x4D, 0xE5, 0x29, 0x7C, 0xFE, 0x20, 0x30, 0x0B, 0xE5, 0x11, 0x00, 0x40, 0x19,
    0x36, 0x00, 0xE1, 0x09, 0x18, 0xF0, 0xE1, 0x23, 0x7C, 0xFE, 0x20, 0x38, 0xDB, 0x21, 0x44, 0x01,
    0x35, 0x20, 0xC5, 0x76, 0x00,
];

fn sieve_check(mem: &[u8; 0x10000]) -> Result<(), String> {
    // There are 1028 primes below 8192.
    let primes = mem[0x4002..0x6000].iter().filter(|&&b| b == 1).count();
    if primes == 1028 {
        Ok(())
    } else {
        Err(format!("sieve: {primes} primes below 8192, not 1028"))
    }
}

/// CRC-16/CCITT (polynomial 1021h, initial FFFFh, bitwise) over 1 KiB at 2000h via IX, 4 times.
///
/// ```text
///         ld sp,0F000h
///         ld a,4 / ld (count),a
/// rep:    ld ix,2000h / ld bc,400h / ld hl,0FFFFh
/// lbyte:  ld a,(ix+0) / xor h / ld h,a / ld e,8
/// lbit:   add hl,hl / jr nc,nox / ld a,h / xor 10h / ld h,a / ld a,l / xor 21h / ld l,a
/// nox:    dec e / jr nz,lbit
///         inc ix / dec bc / ld a,b / or c / jr nz,lbyte
///         ld (result),hl
///         ld hl,count / dec (hl) / jr nz,rep
///         halt
/// count:  db 0                                  ; 0138h
/// result: dw 0                                  ; 0139h
/// ```
const CRC: &[u8] = &[
    0x31, 0x00, 0xF0, 0x3E, 0x04, 0x32, 0x38, 0x01, 0xDD, 0x21, 0x00, 0x20, 0x01, 0x00, 0x04, 0x21,
    0xFF, 0xFF, 0xDD, 0x7E, 0x00, 0xAC, 0x67, 0x1E, 0x08, 0x29, 0x30, 0x08, 0x7C, 0xEE, 0x10, 0x67,
    0x7D, 0xEE, 0x21, 0x6F, 0x1D, 0x20, 0xF2, 0xDD, 0x23, 0x0B, 0x78, 0xB1, 0x20, 0xE4, 0x22, 0x39,
    0x01, 0x21, 0x38, 0x01, 0x35, 0x20, 0xD1, 0x76, 0x00, 0x00, 0x00,
];

fn crc_data(i: usize) -> u8 {
    (i as u8).wrapping_mul(31).wrapping_add(7)
}

fn crc_setup(mem: &mut [u8; 0x10000]) {
    for i in 0..0x400 {
        mem[0x2000 + i] = crc_data(i);
    }
}

fn crc_check(mem: &[u8; 0x10000]) -> Result<(), String> {
    // The same CRC computed here, bytewise-bitwise in Rust.
    let mut crc: u16 = 0xFFFF;
    for i in 0..0x400 {
        crc ^= u16::from(crc_data(i)) << 8;
        for _ in 0..8 {
            crc = if crc & 0x8000 != 0 { (crc << 1) ^ 0x1021 } else { crc << 1 };
        }
    }
    let got = word(mem, 0x139);
    if got == crc {
        Ok(())
    } else {
        Err(format!("crc: {got:04X}h, expected {crc:04X}h"))
    }
}

/// Recursive Fibonacci: fib(18) twice, CALL/RET/PUSH/POP heavy.
///
/// ```text
///         ld sp,0F000h
///         ld a,2 / ld (count),a
/// rep:    ld a,18 / call fib / ld (result),hl
///         ld hl,count / dec (hl) / jr nz,rep
///         halt
/// fib:    cp 2 / jr nc,fib2 / ld h,0 / ld l,a / ret
/// fib2:   push af / dec a / call fib / pop af / push hl / sub 2 / call fib / pop de
///         add hl,de / ret
/// count:  db 0                                  ; 012Eh
/// result: dw 0                                  ; 012Fh
/// ```
const FIB: &[u8] = &[
    0x31, 0x00, 0xF0, 0x3E, 0x02, 0x32, 0x2E, 0x01, 0x3E, 0x12, 0xCD, 0x17, 0x01, 0x22, 0x2F, 0x01,
    0x21, 0x2E, 0x01, 0x35, 0x20, 0xF2, 0x76, 0xFE, 0x02, 0x30, 0x04, 0x26, 0x00, 0x6F, 0xC9, 0xF5,
    0x3D, 0xCD, 0x17, 0x01, 0xF1, 0xE5, 0xD6, 0x02, 0xCD, 0x17, 0x01, 0xD1, 0x19, 0xC9, 0x00, 0x00,
    0x00,
];

fn fib_check(mem: &[u8; 0x10000]) -> Result<(), String> {
    match word(mem, 0x12F) {
        2584 => Ok(()),
        got => Err(format!("fib(18) = {got}, not 2584")),
    }
}

fn arith_check(_: &[u8; 0x10000]) -> Result<(), String> {
    Ok(()) // checked by comparing the two cores' results (see `check_both`)
}

pub const PROGRAMS: [Program; 5] = [
    Program { name: "arith", code: ARITH, setup: no_setup, check: arith_check },
    Program { name: "block", code: BLOCK, setup: block_setup, check: block_check },
    Program { name: "sieve", code: SIEVE, setup: no_setup, check: sieve_check },
    Program { name: "crc16", code: CRC, setup: crc_setup, check: crc_check },
    Program { name: "fib", code: FIB, setup: no_setup, check: fib_check },
];

fn memory(p: &Program) -> Box<[u8; 0x10000]> {
    let mut mem = Box::new([0u8; 0x10000]);
    (p.setup)(&mut mem);
    mem[0x100..0x100 + p.code.len()].copy_from_slice(p.code);
    mem
}

/// Runs `p` to its HALT on robo80's core.
pub fn run_robo80(p: &Program) -> (Run, Box<[u8; 0x10000]>) {
    let mut ram = FlatRam { mem: memory(p) };
    let mut cpu = Z80::new();
    cpu.regs.pc = 0x100;
    let mut instructions = 0;
    while !cpu.regs.halted {
        cpu.step(&mut ram);
        instructions += 1;
    }
    (Run { instructions, tstates: cpu.t.0 }, ram.mem)
}

struct IzRam(Box<[u8; 0x10000]>);

impl iz80::Machine for IzRam {
    fn peek(&mut self, address: u16) -> u8 {
        self.0[address as usize]
    }
    fn poke(&mut self, address: u16, value: u8) {
        self.0[address as usize] = value;
    }
    fn port_in(&mut self, _address: u16) -> u8 {
        0xFF
    }
    fn port_out(&mut self, _address: u16, _value: u8) {}
}

/// Runs `p` to its HALT on iz80 0.5.1.
pub fn run_iz80(p: &Program) -> (Run, Box<[u8; 0x10000]>) {
    let mut ram = IzRam(memory(p));
    let mut cpu = iz80::Cpu::new_z80();
    cpu.registers().set_pc(0x100);
    let mut instructions = 0;
    while !cpu.is_halted() {
        cpu.execute_instruction(&mut ram);
        instructions += 1;
    }
    (Run { instructions, tstates: cpu.cycle_count() }, ram.0)
}

/// Both cores run `p`, leave the expected result and the same memory, and count the same
/// number of instructions.
pub fn check_both(p: &Program) -> Result<u64, String> {
    let (ours, our_mem) = run_robo80(p);
    let (theirs, their_mem) = run_iz80(p);
    (p.check)(&our_mem).map_err(|e| format!("robo80: {e}"))?;
    (p.check)(&their_mem).map_err(|e| format!("iz80: {e}"))?;
    if our_mem[..] != their_mem[..] {
        return Err(format!("{}: robo80 and iz80 leave different memory", p.name));
    }
    if ours.instructions != theirs.instructions {
        return Err(format!(
            "{}: robo80 ran {} instructions, iz80 {}",
            p.name, ours.instructions, theirs.instructions
        ));
    }
    Ok(ours.instructions)
}

/// Host timings of one program on both cores.
#[derive(Clone, Copy, Debug)]
pub struct Figures {
    pub name: &'static str,
    pub instructions: u64,
    pub robo80: Run,
    pub iz80: Run,
    /// Fastest host time of the runs, each core.
    pub robo80_time: Duration,
    pub iz80_time: Duration,
}

fn per_us(n: u64, d: Duration) -> f64 {
    n as f64 / d.as_secs_f64() / 1e6
}

impl Figures {
    /// Million instructions per host second.
    pub fn robo80_mips(&self) -> f64 {
        per_us(self.instructions, self.robo80_time)
    }
    pub fn iz80_mips(&self) -> f64 {
        per_us(self.instructions, self.iz80_time)
    }
    /// Emulated clock: T-states (by each core's own count) per host microsecond.
    pub fn robo80_mhz(&self) -> f64 {
        per_us(self.robo80.tstates, self.robo80_time)
    }
    pub fn iz80_mhz(&self) -> f64 {
        per_us(self.iz80.tstates, self.iz80_time)
    }
    /// robo80's instruction rate over iz80's.
    pub fn ratio(&self) -> f64 {
        self.robo80_mips() / self.iz80_mips()
    }
}

type Runner = fn(&Program) -> (Run, Box<[u8; 0x10000]>);

fn fastest(p: &Program, reps: u32, run: Runner) -> (Run, Duration) {
    let mut best = Duration::MAX;
    let mut what = None;
    for _ in 0..reps.max(1) {
        let start = Instant::now();
        let (r, _) = black_box(run(black_box(p)));
        best = best.min(start.elapsed());
        what = Some(r);
    }
    (what.expect("at least one run"), best)
}

/// Checks every program on both cores, then times each `reps` times per core.
pub fn compare(reps: u32) -> Result<Vec<Figures>, String> {
    let mut figures = Vec::new();
    for p in &PROGRAMS {
        let instructions = check_both(p)?;
        let (robo80, robo80_time) = fastest(p, reps, run_robo80);
        let (iz80, iz80_time) = fastest(p, reps, run_iz80);
        figures.push(Figures { name: p.name, instructions, robo80, iz80, robo80_time, iz80_time });
    }
    Ok(figures)
}

/// The figures as a plain table: a line per program, one for all of them together (total
/// instructions over total time) and the geometric mean of the per-program ratios.
pub fn table(figures: &[Figures], reps: u32) -> String {
    let mut s = format!(
        "Z80 cores, fastest of {reps} runs per program (Mi/s: million instructions per host \
         second; MHz: T-states per host microsecond, each core by its own clock)\n"
    );
    s += &format!(
        "{:<8} {:>10} | {:>12} {:>10} | {:>10} {:>10} | {:>6}\n",
        "program", "instr", "robo80 Mi/s", "robo80 MHz", "iz80 Mi/s", "iz80 MHz", "ratio"
    );
    for f in figures {
        s += &format!(
            "{:<8} {:>10} | {:>12.1} {:>10.1} | {:>10.1} {:>10.1} | {:>5.2}x\n",
            f.name,
            f.instructions,
            f.robo80_mips(),
            f.robo80_mhz(),
            f.iz80_mips(),
            f.iz80_mhz(),
            f.ratio()
        );
    }
    let instructions: u64 = figures.iter().map(|f| f.instructions).sum();
    let ours: Duration = figures.iter().map(|f| f.robo80_time).sum();
    let theirs: Duration = figures.iter().map(|f| f.iz80_time).sum();
    let (ours, theirs) = (per_us(instructions, ours), per_us(instructions, theirs));
    s += &format!(
        "{:<8} {:>10} | {:>12.1} {:>10} | {:>10.1} {:>10} | {:>5.2}x\n",
        "all",
        instructions,
        ours,
        "",
        theirs,
        "",
        ours / theirs
    );
    // The total is dominated by the longest program; the geometric mean weighs each alike.
    let logs: f64 = figures.iter().map(|f| f.ratio().ln()).sum();
    let geomean = (logs / figures.len().max(1) as f64).exp();
    s += &format!("{:<8} {:>10} | {:>23} | {:>21} | {:>5.2}x\n", "geomean", "", "", "", geomean);
    s
}
