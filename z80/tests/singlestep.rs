//! Conformance: the SingleStepTests Z80 suite (v1, 1,604,000 single-instruction tests).
//!
//! For every test this checks every field of `final`, the RAM, the `ports` list, the T-state
//! count (the length of `cycles`), and that every memory and I/O access the core reports lands
//! on the T-state where `cycles` shows its strobe, with its address and data — so bus timing is
//! checked, not only totals.
//!
//! The archive's path comes from `ROBO80_SST`: the `singlestep-v1.tar.zst` file or the folder
//! holding it (see `../shared/z80/README.md`). Without it the test is reported as *ignored*
//! (this file has its own small harness, `harness = false`, so the skip shows in `cargo
//! test`'s counts instead of passing as `ok`), and fails when `ROBO80_REQUIRE_DATA=1` (set by
//! `.ci/run`).
//! `ROBO80_SST_FILTER=dd` runs only the opcode files whose names start with `dd`.

use robo80_z80::{Bus, Tstates, Z80};
use serde::Deserialize;
use std::collections::BTreeMap;
use std::io::Read;
use std::sync::mpsc;
use std::sync::{Arc, Mutex};

#[derive(Deserialize)]
struct State {
    pc: u16,
    sp: u16,
    a: u8,
    b: u8,
    c: u8,
    d: u8,
    e: u8,
    f: u8,
    h: u8,
    l: u8,
    i: u8,
    r: u8,
    ei: u8,
    wz: u16,
    ix: u16,
    iy: u16,
    af_: u16,
    bc_: u16,
    de_: u16,
    hl_: u16,
    im: u8,
    p: u8,
    q: u8,
    iff1: u8,
    iff2: u8,
    ram: Vec<(u16, u8)>,
}

#[derive(Deserialize)]
struct Test<'a> {
    name: String,
    initial: State,
    #[serde(rename = "final")]
    fin: State,
    #[serde(borrow)]
    cycles: Vec<(u16, Option<u8>, &'a str)>,
    #[serde(default, borrow)]
    ports: Vec<(u16, u8, &'a str)>,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Kind {
    Fetch,
    Read,
    Write,
    In,
    Out,
}

impl Kind {
    /// The pins the suite logs at the strobe T-state of this kind of access.
    fn pins(self) -> &'static str {
        match self {
            Kind::Fetch | Kind::Read => "r-m-",
            Kind::Write => "-wm-",
            Kind::In => "r--i",
            Kind::Out => "-w-i",
        }
    }
}

struct Access {
    kind: Kind,
    addr: u16,
    value: u8,
    t: u64,
}

/// 64 KiB of RAM that logs every access; port reads answer from the test's `ports` list.
struct TestBus {
    mem: Vec<u8>,
    log: Vec<Access>,
    port_reads: Vec<u8>,
    next_port_read: usize,
}

impl Bus for TestBus {
    fn fetch(&mut self, addr: u16, t: Tstates) -> u8 {
        let value = self.mem[addr as usize];
        self.log.push(Access { kind: Kind::Fetch, addr, value, t: t.0 });
        value
    }
    fn read(&mut self, addr: u16, t: Tstates) -> u8 {
        let value = self.mem[addr as usize];
        self.log.push(Access { kind: Kind::Read, addr, value, t: t.0 });
        value
    }
    fn write(&mut self, addr: u16, value: u8, t: Tstates) {
        self.mem[addr as usize] = value;
        self.log.push(Access { kind: Kind::Write, addr, value, t: t.0 });
    }
    fn input(&mut self, port: u16, t: Tstates) -> u8 {
        let value = self.port_reads.get(self.next_port_read).copied().unwrap_or(0xFF);
        self.next_port_read += 1;
        self.log.push(Access { kind: Kind::In, addr: port, value, t: t.0 });
        value
    }
    fn output(&mut self, port: u16, value: u8, t: Tstates) {
        self.log.push(Access { kind: Kind::Out, addr: port, value, t: t.0 });
    }
}

/// Runs one test; returns the names of the fields that differ (empty = pass).
fn run_test(test: &Test<'_>, bus: &mut TestBus) -> Vec<String> {
    let init = &test.initial;
    for &(addr, v) in &init.ram {
        bus.mem[addr as usize] = v;
    }
    bus.log.clear();
    bus.port_reads.clear();
    bus.port_reads.extend(test.ports.iter().filter(|p| p.2 == "r").map(|p| p.1));
    bus.next_port_read = 0;

    let mut cpu = Z80::new();
    {
        let r = &mut cpu.regs;
        r.pc = init.pc;
        r.sp = init.sp;
        r.a = init.a;
        r.f = init.f;
        r.b = init.b;
        r.c = init.c;
        r.d = init.d;
        r.e = init.e;
        r.h = init.h;
        r.l = init.l;
        r.i = init.i;
        r.r = init.r;
        r.ei = init.ei != 0;
        r.wz = init.wz;
        r.ix = init.ix;
        r.iy = init.iy;
        r.af_ = init.af_;
        r.bc_ = init.bc_;
        r.de_ = init.de_;
        r.hl_ = init.hl_;
        r.im = init.im;
        r.p = init.p != 0;
        r.q = init.q;
        r.iff1 = init.iff1 != 0;
        r.iff2 = init.iff2 != 0;
    }
    cpu.t = Tstates(0);
    cpu.step(bus);
    // A test never holds chained prefixes, but finish one if the core left it pending.
    while cpu.pending_prefix != 0 {
        cpu.step(bus);
    }

    let mut bad = Vec::new();
    let fin = &test.fin;
    let r = &cpu.regs;
    let fields: [(&str, u16, u16); 25] = [
        ("pc", r.pc, fin.pc),
        ("sp", r.sp, fin.sp),
        ("a", r.a as u16, fin.a as u16),
        ("f", r.f as u16, fin.f as u16),
        ("b", r.b as u16, fin.b as u16),
        ("c", r.c as u16, fin.c as u16),
        ("d", r.d as u16, fin.d as u16),
        ("e", r.e as u16, fin.e as u16),
        ("h", r.h as u16, fin.h as u16),
        ("l", r.l as u16, fin.l as u16),
        ("i", r.i as u16, fin.i as u16),
        ("r", r.r as u16, fin.r as u16),
        ("ei", r.ei as u16, fin.ei as u16),
        ("wz", r.wz, fin.wz),
        ("ix", r.ix, fin.ix),
        ("iy", r.iy, fin.iy),
        ("af_", r.af_, fin.af_),
        ("bc_", r.bc_, fin.bc_),
        ("de_", r.de_, fin.de_),
        ("hl_", r.hl_, fin.hl_),
        ("im", r.im as u16, fin.im as u16),
        ("p", r.p as u16, fin.p as u16),
        ("q", r.q as u16, fin.q as u16),
        ("iff1", r.iff1 as u16, fin.iff1 as u16),
        ("iff2", r.iff2 as u16, fin.iff2 as u16),
    ];
    for (name, got, want) in fields {
        if got != want {
            bad.push(format!("{name}: got {got:#x}, want {want:#x}"));
        }
    }
    for &(addr, want) in &fin.ram {
        let got = bus.mem[addr as usize];
        if got != want {
            bad.push(format!("ram[{addr:#06x}]: got {got:#04x}, want {want:#04x}"));
        }
    }

    // Ports: the I/O accesses, in order, as (port, value, direction).
    let io: Vec<(u16, u8, &str)> = bus
        .log
        .iter()
        .filter_map(|a| match a.kind {
            Kind::In => Some((a.addr, a.value, "r")),
            Kind::Out => Some((a.addr, a.value, "w")),
            _ => None,
        })
        .collect();
    if io != test.ports {
        bad.push(format!("ports: got {io:?}, want {:?}", test.ports));
    }

    // T-states.
    if cpu.t.0 != test.cycles.len() as u64 {
        bad.push(format!("tstates: got {}, want {}", cpu.t.0, test.cycles.len()));
    }

    // Bus timing: every reported access at its strobe T-state, and nothing else strobed.
    for acc in &bus.log {
        let t = acc.t as usize;
        let Some(&(addr, data, pins)) = test.cycles.get(t) else {
            bad.push(format!("bus: {:?} at T{} past the end", acc.kind, t));
            continue;
        };
        if pins != acc.kind.pins() || addr != acc.addr {
            bad.push(format!(
                "bus: {:?} {:#06x} at T{t}, but the log shows {pins} {addr:#06x} there",
                acc.kind, acc.addr
            ));
            continue;
        }
        // Written data is on the bus with the strobe; read data one T-state later.
        let data_t = match acc.kind {
            Kind::Write | Kind::Out => Some(data),
            _ => test.cycles.get(t + 1).map(|c| c.1),
        };
        if data_t != Some(Some(acc.value)) {
            bad.push(format!(
                "bus: {:?} {:#06x} at T{t} carries {:#04x}, the log shows {:?}",
                acc.kind, acc.addr, acc.value, data_t
            ));
        }
    }
    let strobes = test.cycles.iter().filter(|c| c.2 != "----").count();
    if strobes != bus.log.len() {
        bad.push(format!("bus: {} accesses reported, the log strobes {}", bus.log.len(), strobes));
    }

    for &(addr, _) in &init.ram {
        bus.mem[addr as usize] = 0;
    }
    for acc in &bus.log {
        if matches!(acc.kind, Kind::Write) {
            bus.mem[acc.addr as usize] = 0;
        }
    }
    bad
}

#[derive(Default)]
struct FileResult {
    passed: u64,
    failed: u64,
    first: Vec<(String, Vec<String>)>,
}

fn run_file(json: &str) -> Result<FileResult, String> {
    let tests: Vec<Test<'_>> = serde_json::from_str(json).map_err(|e| e.to_string())?;
    let mut bus = TestBus {
        mem: vec![0; 0x10000],
        log: Vec::new(),
        port_reads: Vec::new(),
        next_port_read: 0,
    };
    let mut res = FileResult::default();
    for test in &tests {
        let bad = run_test(test, &mut bus);
        if bad.is_empty() {
            res.passed += 1;
        } else {
            res.failed += 1;
            if res.first.len() < 3 {
                res.first.push((test.name.clone(), bad));
            }
        }
    }
    Ok(res)
}

/// The archive named by `ROBO80_SST`: the file itself, or the folder it is in.
fn archive_path() -> Option<std::path::PathBuf> {
    let p = std::path::PathBuf::from(std::env::var_os("ROBO80_SST")?);
    Some(if p.is_dir() { p.join("singlestep-v1.tar.zst") } else { p })
}

/// libtest's protocol in miniature: one test, reported as passed, failed or ignored.
fn main() -> std::process::ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.iter().any(|a| a == "--list") {
        println!("singlestep_v1: test");
        return std::process::ExitCode::SUCCESS;
    }
    if args.iter().any(|a| !a.starts_with('-') && !"singlestep_v1".contains(a.as_str())) {
        println!("\nrunning 0 tests\n\ntest result: ok. 0 passed; 0 failed; 0 ignored; 0 measured; 1 filtered out\n");
        return std::process::ExitCode::SUCCESS;
    }
    println!("\nrunning 1 test");
    let required = std::env::var("ROBO80_REQUIRE_DATA").is_ok_and(|v| v == "1");
    let Some(path) = archive_path() else {
        if required {
            println!(
                "test singlestep_v1 ... FAILED\nROBO80_REQUIRE_DATA=1 but ROBO80_SST is not set"
            );
            println!("\ntest result: FAILED. 0 passed; 1 failed; 0 ignored; 0 measured; 0 filtered out\n");
            return std::process::ExitCode::from(101);
        }
        println!("test singlestep_v1 ... ignored, needs ROBO80_SST (the singlestep-v1.tar.zst file or its folder; see README)");
        println!("\ntest result: ok. 0 passed; 0 failed; 1 ignored; 0 measured; 0 filtered out\n");
        return std::process::ExitCode::SUCCESS;
    };
    match std::panic::catch_unwind(|| singlestep_v1(&path)) {
        Ok(()) => {
            println!("test singlestep_v1 ... ok");
            println!(
                "\ntest result: ok. 1 passed; 0 failed; 0 ignored; 0 measured; 0 filtered out\n"
            );
            std::process::ExitCode::SUCCESS
        }
        Err(_) => {
            println!("test singlestep_v1 ... FAILED");
            println!("\ntest result: FAILED. 0 passed; 1 failed; 0 ignored; 0 measured; 0 filtered out\n");
            std::process::ExitCode::from(101)
        }
    }
}

fn singlestep_v1(path: &std::path::Path) {
    let path = path.display().to_string();
    let filter = std::env::var("ROBO80_SST_FILTER").unwrap_or_default();
    let file = std::fs::File::open(&path).unwrap_or_else(|e| panic!("cannot open {path}: {e}"));
    // ruzstd, a pure-Rust decoder: the C library's build alone took 145 s of CI's two cores.
    // The suite's frame has a 1 GiB window (`zstd --long=30`), which ruzstd accepts as is.
    let decoder = ruzstd::decoding::StreamingDecoder::new(std::io::BufReader::new(file))
        .unwrap_or_else(|e| panic!("{path}: not a zstd stream: {e}"));
    let mut archive = tar::Archive::new(decoder);

    let results: Arc<Mutex<BTreeMap<String, Result<FileResult, String>>>> = Default::default();
    let workers = std::thread::available_parallelism().map_or(2, |n| n.get()).max(1);
    let (tx, rx) = mpsc::sync_channel::<(String, String)>(workers * 2);
    let rx = Arc::new(Mutex::new(rx));
    let handles: Vec<_> = (0..workers)
        .map(|_| {
            let rx = Arc::clone(&rx);
            let results = Arc::clone(&results);
            std::thread::spawn(move || loop {
                let next = rx.lock().unwrap().recv();
                let Ok((name, json)) = next else { break };
                let res = run_file(&json);
                results.lock().unwrap().insert(name, res);
            })
        })
        .collect();

    for entry in archive.entries().expect("tar entries") {
        let mut entry = entry.expect("tar entry");
        let name = entry.path().expect("entry path").to_string_lossy().into_owned();
        let Some(stem) = name.strip_prefix("v1/").and_then(|n| n.strip_suffix(".json")) else {
            continue;
        };
        if !stem.starts_with(&filter) {
            continue;
        }
        let mut json = String::new();
        entry.read_to_string(&mut json).expect("read json");
        tx.send((stem.to_string(), json)).expect("worker alive");
    }
    drop(tx);
    for h in handles {
        h.join().expect("worker panicked");
    }

    let results = results.lock().unwrap();
    let (mut passed, mut failed) = (0u64, 0u64);
    let mut report = Vec::new();
    for (file, res) in results.iter() {
        match res {
            Ok(r) => {
                passed += r.passed;
                failed += r.failed;
                if r.failed > 0 {
                    report.push(format!("  {file}: {} failed", r.failed));
                    for (test, fields) in r.first.iter().take(1) {
                        for f in fields.iter().take(4) {
                            report.push(format!("      {test}: {f}"));
                        }
                    }
                }
            }
            Err(e) => {
                failed += 1000;
                report.push(format!("  {file}: unreadable: {e}"));
            }
        }
    }
    println!("singlestep: {passed} passed, {failed} failed");
    for line in report.iter().take(400) {
        println!("{line}");
    }
    assert_eq!(failed, 0, "SingleStepTests failures (first listed above)");
    if filter.is_empty() {
        assert_eq!(passed, 1_604_000, "the suite holds 1,604,000 tests");
    }
}
