//! `robo80 asm SRC.asm [-o ROM.bin] [--listing FILE] [--symbols FILE] [--size N] [--fill BYTE]`
//!
//! Assembles with the robo80-rom assembler. On errors every diagnostic goes to stderr and the
//! exit status is 1; outputs are written to temporary files and renamed into place only after
//! the whole assembly succeeded, so no half-written file is left behind.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// Assemble Z80 source (Zilog syntax) into a ROM image.
#[derive(Debug, Clone, clap::Args)]
pub struct AsmArgs {
    /// The source file.
    pub src: PathBuf,
    /// The image to write (default: SRC with the extension .bin).
    #[arg(short = 'o', long = "output", value_name = "ROM.bin")]
    pub output: Option<PathBuf>,
    /// Also write a listing (line, address, bytes, source).
    #[arg(long, value_name = "FILE")]
    pub listing: Option<PathBuf>,
    /// Also write the symbol table, one `NAME EQU 0xVALUE` line per symbol, sorted by name.
    #[arg(long, value_name = "FILE")]
    pub symbols: Option<PathBuf>,
    /// Pad the image to N bytes (e.g. 32768, 8000h); an error if it is larger.
    #[arg(long, value_name = "N", value_parser = parse_size)]
    pub size: Option<usize>,
    /// The byte used for padding (default 0xFF, as an erased EPROM reads).
    #[arg(long, value_name = "BYTE", value_parser = parse_byte, default_value = "0xFF")]
    pub fill: u8,
}

fn parse_size(s: &str) -> Result<usize, String> {
    match robo80_rom::parse_number(s) {
        Some(v) if (0..=0x10000).contains(&v) => Ok(v as usize),
        _ => Err(format!("expected a size 0..65536 (e.g. 32768 or 8000h), found `{s}`")),
    }
}

fn parse_byte(s: &str) -> Result<u8, String> {
    match robo80_rom::parse_number(s) {
        Some(v) if (0..=255).contains(&v) => Ok(v as u8),
        _ => Err(format!("expected a byte 0..255 (e.g. 0xFF), found `{s}`")),
    }
}

/// Run the subcommand; diagnostics to stderr.
pub fn run(args: AsmArgs) -> ExitCode {
    let mut err = std::io::stderr().lock();
    match execute(&args, &mut err) {
        Ok(()) => ExitCode::SUCCESS,
        Err(()) => ExitCode::from(1),
    }
}

/// The work of `run`, with stderr passed in (for tests). `Err` means exit status 1.
pub fn execute(args: &AsmArgs, err: &mut dyn Write) -> Result<(), ()> {
    let asm = match robo80_rom::assemble_file(&args.src) {
        Ok(a) => a,
        Err(e) => {
            let _ = write!(err, "{}", e.render());
            return Err(());
        }
    };
    if !asm.warnings.items.is_empty() {
        let _ = write!(err, "{}", asm.warnings.render());
    }
    let image = match args.size {
        Some(size) => match asm.rom.padded(size, args.fill) {
            Ok(v) => v,
            Err(e) => {
                let _ = writeln!(err, "error: {}: {e}", args.src.display());
                return Err(());
            }
        },
        None => asm.rom.image.clone(),
    };
    let output = args.output.clone().unwrap_or_else(|| args.src.with_extension("bin"));
    let mut files: Vec<(PathBuf, Vec<u8>)> = vec![(output, image)];
    if let Some(p) = &args.listing {
        files.push((p.clone(), asm.rom.listing_text().into_bytes()));
    }
    if let Some(p) = &args.symbols {
        files.push((p.clone(), asm.rom.symbols_text().into_bytes()));
    }
    let same_as_src = |p: &Path| match (std::fs::canonicalize(p), std::fs::canonicalize(&args.src))
    {
        (Ok(a), Ok(b)) => a == b,
        _ => p == args.src,
    };
    if let Some((p, _)) = files.iter().find(|(p, _)| same_as_src(p)) {
        let _ =
            writeln!(err, "error: {} is the source file; refusing to overwrite it", p.display());
        return Err(());
    }
    write_all_or_nothing(&files).map_err(|e| {
        let _ = writeln!(err, "error: {e}");
    })
}

fn temp_path(p: &Path) -> PathBuf {
    let name = p.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    p.with_file_name(format!(".{name}.robo80-tmp-{}", std::process::id()))
}

/// Write every file to a temporary beside it, then rename them all into place; on any failure
/// remove the temporaries and leave the targets untouched.
pub fn write_all_or_nothing(files: &[(PathBuf, Vec<u8>)]) -> Result<(), String> {
    let mut temps = Vec::new();
    let cleanup = |temps: &[PathBuf]| {
        for t in temps {
            let _ = std::fs::remove_file(t);
        }
    };
    for (path, bytes) in files {
        let tmp = temp_path(path);
        if let Err(e) = std::fs::write(&tmp, bytes) {
            cleanup(&temps);
            let _ = std::fs::remove_file(&tmp);
            return Err(format!("cannot write {}: {e}", path.display()));
        }
        temps.push(tmp);
    }
    for (k, (path, _)) in files.iter().enumerate() {
        if let Err(e) = std::fs::rename(&temps[k], path) {
            cleanup(&temps[k..]);
            return Err(format!("cannot write {}: {e}", path.display()));
        }
    }
    Ok(())
}
