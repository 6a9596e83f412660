//! The edits made to an experiment's TOML table before it is parsed: `--set` overrides,
//! `controller.preset`, the default formulation kind.

use crate::error::input;

/// `controller.preset`: a named set of `[controller]` keys, filled in where the file does not give them.
/// `"paper"` runs the laws (5), (7), (9) as the paper writes them: the literal formulation (the full state
/// tracked, `K1` feedback), no lead (`lead = 0`), the exact pseudo-inverse (`damping = 0`) and learning that
/// accumulates at the torque limits too (`anti_windup = false`); see
/// docs/algorithm.md, "Departures from the paper". True if a preset was applied.
pub(crate) fn apply_preset(table: &mut toml::Table) -> crate::Result<bool> {
    let Some(c) = table.get_mut("controller").and_then(|c| c.as_table_mut()) else { return Ok(false) };
    let Some(preset) = c.remove("preset") else { return Ok(false) };
    match preset.as_str() {
        Some("paper") => {
            let mut literal = toml::Table::new();
            literal.insert("kind".into(), toml::Value::String("literal".into()));
            for (k, v) in [
                ("formulation", toml::Value::Table(literal)),
                ("lead", toml::Value::Integer(0)),
                ("damping", toml::Value::Float(0.0)),
                ("anti_windup", toml::Value::Boolean(false)),
            ] {
                c.entry(k).or_insert(v);
            }
            Ok(true)
        }
        _ => Err(
            input!(Config @ "controller.preset"; "invalid `controller.preset`: {preset} is not a preset; the one preset is \"paper\""),
        ),
    }
}

/// `controller.formulation` without `kind` is the default formulation's, `composite` (so that
/// `--set controller.formulation.kp=[100]` works on a file that names no formulation). True if it was added.
pub(crate) fn default_formulation_kind(table: &mut toml::Table) -> bool {
    default_kind(table, "formulation", |_| "composite")
}

/// A `[controller.nominal]` table without `kind` gets the kind its keys imply: `inertia` a diagonal inertia,
/// `rows` a matrix, anything else (`scale`, `diagonal`, `along_path`, or nothing) the model's. Returns
/// whether it added one.
pub(crate) fn default_nominal_kind(table: &mut toml::Table) -> bool {
    default_kind(table, "nominal", |n| {
        if n.contains_key("inertia") {
            "diagonal_inertia"
        } else if n.contains_key("rows") {
            "matrix"
        } else {
            "model"
        }
    })
}

/// Give the table `controller.<section>`, if it has no `kind`, the kind `pick` chooses from its keys. True
/// if it was added.
fn default_kind(table: &mut toml::Table, section: &str, pick: impl Fn(&toml::Table) -> &'static str) -> bool {
    let Some(t) = table
        .get_mut("controller")
        .and_then(|c| c.as_table_mut())
        .and_then(|c| c.get_mut(section))
        .and_then(|f| f.as_table_mut())
    else {
        return false;
    };
    if t.contains_key("kind") {
        return false;
    }
    let kind = pick(t);
    t.insert("kind".into(), toml::Value::String(kind.into()));
    true
}

/// Set a dotted key in a TOML table, creating tables on the way.
pub fn apply_override(table: &mut toml::Table, assignment: &str) -> crate::Result<()> {
    let (key, value) =
        assignment.split_once('=').ok_or_else(|| input!("expected key=value, e.g. controller.lead=0"))?;
    let value: toml::Value = match toml::from_str::<toml::Table>(&format!("v = {value}")) {
        Ok(mut t) => t.remove("v").expect("parsed key"),
        Err(_) => toml::Value::String(value.to_string()),
    };
    let parts: Vec<&str> = key.trim().split('.').collect();
    if parts.iter().any(|p| p.is_empty()) {
        return Err(input!("`{key}` is not a dotted key"));
    }
    let mut t = table;
    for p in &parts[..parts.len() - 1] {
        let entry = t.entry(p.to_string()).or_insert_with(|| toml::Value::Table(toml::Table::new()));
        t = entry.as_table_mut().ok_or_else(|| input!("`{p}` in `{key}` is not a table"))?;
    }
    t.insert(parts[parts.len() - 1].to_string(), value);
    Ok(())
}
