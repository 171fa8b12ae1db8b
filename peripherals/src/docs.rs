//! Generated sections of `docs/hardware.md`: every block between
//! `<!-- BEGIN generated:NAME -->` and `<!-- END generated:NAME -->` is produced from the code's
//! own tables, so the reference cannot drift from the devices. The test
//! `peripherals/tests/hardware_doc.rs` fails when the file differs; run it with
//! `ROBO80_BLESS_DOCS=1` to rewrite the blocks.

use crate::regs::RegisterBlock;

/// Register tables that appear in the docs.
pub fn register_blocks() -> Vec<&'static RegisterBlock> {
    vec![
        &crate::intc::REGISTERS,
        &crate::timer::REGISTERS,
        &crate::sonar::REGISTERS,
        &crate::motor::driver::REGISTERS,
        &crate::ir::REGISTERS,
        &crate::panel::REGISTERS,
        &crate::dwarf::ADDRESS_LAYOUT,
        &crate::dwarf::DATA_LAYOUT,
    ]
}

/// Every generated block: (marker name, content).
pub fn generated_blocks() -> Vec<(String, String)> {
    let mut v: Vec<(String, String)> =
        register_blocks().into_iter().map(|b| (b.device.to_string(), b.markdown())).collect();
    v.push(("ports".into(), crate::portmap::ports_markdown()));
    v.push(("irqs".into(), crate::portmap::irqs_markdown()));
    v
}

/// `doc` with every generated block replaced by the code's version; an error names a marker
/// that is missing or unterminated.
pub fn regenerate(doc: &str) -> Result<String, String> {
    let mut out = doc.to_string();
    for (name, content) in generated_blocks() {
        let begin = format!("<!-- BEGIN generated:{name} -->");
        let end = format!("<!-- END generated:{name} -->");
        let b = out
            .find(&begin)
            .ok_or_else(|| format!("docs/hardware.md: marker `{begin}` not found"))?;
        let after = b + begin.len();
        let e = out[after..]
            .find(&end)
            .ok_or_else(|| format!("docs/hardware.md: marker `{end}` not found after its BEGIN"))?
            + after;
        out.replace_range(after..e, &format!("\n{content}\n"));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_register_table_is_well_formed() {
        for b in register_blocks() {
            b.validate().unwrap();
        }
    }

    #[test]
    fn regenerate_replaces_only_inside_markers() {
        let mut doc = String::from("# head\n");
        for (name, _) in generated_blocks() {
            doc.push_str(&format!("<!-- BEGIN generated:{name} -->\nstale\n<!-- END generated:{name} -->\nhand text {name}\n"));
        }
        let new = regenerate(&doc).unwrap();
        assert!(!new.contains("stale"));
        assert!(new.starts_with("# head\n") && new.contains("hand text sonar\n"));
        assert!(new.contains("| 2 | START | W | 1 = start a ping on SET"));
        assert_eq!(regenerate(&new).unwrap(), new, "idempotent");
    }

    #[test]
    fn missing_marker_is_reported() {
        let err = regenerate("nothing here").unwrap_err();
        assert!(err.contains("BEGIN generated:intc"), "{err}");
    }
}
