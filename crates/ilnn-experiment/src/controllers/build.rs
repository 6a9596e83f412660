//! Any controller of a registry, built for an experiment, with its warnings and its derived settings.

use crate::controllers::built::Built;
use crate::controllers::registry::{BuildContext, ControllerEntry};
use crate::error::{Result, input};
use crate::kind::ControllerKind;
use crate::setup::experiment_setup::Setup;

/// Build controller `kind` of `cx.registry` for the experiment, a baseline with its feedback derived from
/// `cx.ilnn_gains` ([`crate::plumbing::ilnn_gain_choice`]); its report with its warnings and, for a baseline whose
/// feedback was derived, its section as run. A `[baselines.*]` section no entry owns is refused first.
pub fn build(kind: ControllerKind, cx: &BuildContext<'_>, setup: &mut Setup) -> Result<Built> {
    let le = cx.le;
    if let Some(e) = cx.registry.unknown_sections(&le.exp.baselines).into_iter().next() {
        return Err(crate::setup::experiment_setup::in_file(le, e));
    }
    let entry = cx.registry.get(kind).ok_or_else(|| {
        input!("{}: unknown controller `{kind}`; choose from {}", le.path.display(), cx.registry.names())
    })?;
    if !entry.task_space() && le.exp.task.is_some() {
        return Err(input!(
            "{}: controller `{kind}` tracks joints only; task space (`[task]`) runs with `ilnn`",
            le.path.display()
        ));
    }
    let mut built = entry.build(cx, setup)?;
    built.report.warnings = entry.warnings(le, &built.report);
    if let Some(settings) = derived_section(entry, &built) {
        built.report.baseline.as_mut().expect("a derived section comes from a baseline's report").settings =
            Some(settings);
    }
    Ok(built)
}

/// The entry's own section of the derived `[baselines]`, when any of its keys was derived.
fn derived_section(entry: &dyn ControllerEntry, built: &Built) -> Option<serde_json::Value> {
    let b = &built.report.baseline.as_ref()?.derivation;
    let prefix = format!("{}.", entry.section()?);
    if !b.derived.iter().any(|k| k.starts_with(&prefix)) {
        return None;
    }
    entry.section_json(&b.config)
}
