//! Build script of the Python extension: each controller class's docstring lists its settings keys with
//! their units, defaults and meaning, taken from the tables of `docs/config.md` (the one reference of every
//! key), so `help(ilnn.Pd)` says what `docs/config.md` says. One file per section in `OUT_DIR`
//! (`settings_<section>.txt`), included by the classes' `#[doc = include_str!(...)]`.

use std::path::Path;

/// The sections: (file name, the table's heading in docs/config.md, the key prefix of its rows, the section
/// as a TOML table name).
const SECTIONS: &[(&str, &str, &str, &str)] = &[
    ("controller", "## `[controller]`", "", "[controller]"),
    ("rbf", "## `[baselines.*]`", "rbf.", "[baselines.rbf]"),
    ("pd", "## `[baselines.*]`", "pd.", "[baselines.pd]"),
    ("pd_ilc", "## `[baselines.*]`", "pd_ilc.", "[baselines.pd_ilc]"),
    ("ct", "## `[baselines.*]`", "ct.", "[baselines.ct]"),
];

/// Keys of an experiment file's table that are edits of the file at load time, not settings a class takes.
const FILE_ONLY: &[&str] = &["preset"];

/// The rows `| key | type | default | meaning |` of the table under `heading`, as cells.
fn table(doc: &str, heading: &str) -> Vec<Vec<String>> {
    let Some(at) = doc.find(heading) else { panic!("docs/config.md has no `{heading}`") };
    doc[at..]
        .lines()
        .skip(1)
        .skip_while(|l| !l.starts_with('|'))
        .take_while(|l| l.starts_with('|'))
        .skip(2)
        .map(|l| {
            let cells = l.trim().trim_matches('|').replace("\\|", "\u{1}");
            cells.split('|').map(|c| c.trim().replace('\u{1}', "|")).collect()
        })
        .collect()
}

/// A row's keys (`` `pd.kp`, `pd.kd` ``) without `prefix`, when every key has it.
fn keys(cell: &str, prefix: &str) -> Option<String> {
    let keys: Vec<&str> = cell.split(", ").map(|k| k.trim_matches('`')).collect();
    let stripped: Option<Vec<&str>> = keys.iter().map(|k| k.strip_prefix(prefix)).collect();
    stripped.map(|k| k.join(", "))
}

fn main() {
    let manifest = std::env::var("CARGO_MANIFEST_DIR").expect("cargo sets CARGO_MANIFEST_DIR");
    let path = Path::new(&manifest).join("../../docs/config.md");
    println!("cargo::rerun-if-changed={}", path.display());
    let doc = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()));
    let out = std::env::var("OUT_DIR").expect("cargo sets OUT_DIR");
    for (file, heading, prefix, section) in SECTIONS {
        let mut text = format!(
            "\nSettings: the keys of `{section}` (docs/config.md), as a dict or keyword arguments; a key left \
             out takes its default (*auto*: derived from the model by `from_experiment`; the value in brackets \
             is the fixed default used here).\n\n"
        );
        let mut count = 0;
        for row in table(&doc, heading) {
            let [key, kind, default, meaning] = &row[..] else { continue };
            let Some(key) = keys(key, prefix) else { continue };
            if FILE_ONLY.contains(&key.as_str()) {
                text.push_str(&format!("- ({key}: experiment files only, not a setting of this class: {meaning})\n"));
                continue;
            }
            text.push_str(&format!("- {key} ({kind}; default {default}): {meaning}\n"));
            count += 1;
        }
        assert!(count > 0, "docs/config.md lists no `{prefix}` key under `{heading}`");
        std::fs::write(Path::new(&out).join(format!("settings_{file}.txt")), text).expect("OUT_DIR is writable");
    }
}
