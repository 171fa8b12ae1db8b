//! Assembler and disassembler throughput: a 20 000-line program built from every documented
//! instruction form, and the disassembly of the 32 KiB it makes.

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use robo80_rom::{assemble_source, disasm::no_labels, disassemble, MemLoader};

fn program(lines: usize) -> String {
    // Every canonical unprefixed/CB/ED/DD/FD form, as the disassembler spells it.
    let mut forms = Vec::new();
    for op in 0..=255u8 {
        for head in [vec![op], vec![0xCB, op], vec![0xED, op], vec![0xDD, op], vec![0xFD, op]] {
            let mut b = head;
            b.extend_from_slice(&[0x05, 0x34, 0x12]);
            let (len, text) = robo80_rom::decode(&b, 0, &no_labels);
            if !text.starts_with("DB") && !text.contains("JR") && !text.contains("DJNZ") && len > 0
            {
                forms.push(text);
            }
        }
    }
    let mut src = String::from("  org 0\n");
    for i in 0..lines {
        src.push_str("  ");
        src.push_str(&forms[(i * 7919) % forms.len()]);
        src.push('\n');
    }
    src
}

fn bench(c: &mut Criterion) {
    let src = program(20_000);
    let mut g = c.benchmark_group("rom");
    g.throughput(Throughput::Elements(20_000));
    g.bench_function("assemble 20000 lines", |b| {
        b.iter(|| {
            assemble_source("bench.asm", &src, &MemLoader::default()).map(|a| a.rom.image.len())
        })
    });
    let image = assemble_source("bench.asm", &src, &MemLoader::default())
        .expect("bench program assembles")
        .rom
        .image;
    g.throughput(Throughput::Bytes(image.len() as u64));
    g.bench_function("disassemble the image", |b| {
        b.iter(|| disassemble(&image, 0, &no_labels).len())
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
