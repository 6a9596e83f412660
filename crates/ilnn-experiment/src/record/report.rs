//! `report.html`: one self-contained page (no network, no file beside it needed) for a run folder, a
//! comparison folder or a suite folder, built from the files the folder already holds: the summary and the
//! warnings, the learning curves, the tracking, error and torque plots (their SVG inlined), and for a
//! comparison or a suite its table, sortable by any column.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use crate::error::{Result, input};
use crate::record::out_dir::write_atomic;
use crate::record::run_folder as names;

/// The summary's fields the page shows, in order, with their labels.
const SUMMARY_FIELDS: &[(&str, &str)] = &[
    ("controller", "controller"),
    ("experiment", "experiment file"),
    ("model", "model"),
    ("joints", "joints"),
    ("unit", "unit of the errors"),
    ("samples", "samples per trial"),
    ("sample_period", "sample period (s)"),
    ("trials_run", "trials run"),
    ("first_trial_below", "first trial below the threshold"),
    ("final_max_abs_error", "final max error"),
    ("peak_error", "peak error"),
    ("peak_torque", "peak torque"),
    ("predicted_contraction", "predicted contraction per trial"),
    ("measured_contraction", "measured contraction per trial"),
    ("diverged", "diverged"),
    ("interrupted", "interrupted"),
    ("failure", "failure"),
];

/// A run's plots, in the order shown, with their captions.
const RUN_PLOTS: &[(&str, &str)] = &[
    (names::LEARNING_CURVE, "Learning curve: the largest error of each trial"),
    (names::TRACKING_PLOT, "Tracking: desired and measured, first and last kept trial"),
    (names::ERROR_PLOT, "Error over time"),
    (names::TORQUE_PLOT, "Torque over time"),
    (names::PATH_PLOT, "Path in the task plane"),
];

/// Sorts a `table.sortable` by the column whose header is clicked (numbers as numbers), again to reverse.
const SORT_SCRIPT: &str = r#"
document.querySelectorAll("table.sortable th").forEach(function (th, column) {
  th.addEventListener("click", function () {
    var body = th.closest("table").tBodies[0];
    var rows = Array.prototype.slice.call(body.rows);
    var ascending = th.getAttribute("data-order") !== "ascending";
    rows.sort(function (a, b) {
      var x = a.cells[column].textContent, y = b.cells[column].textContent;
      var nx = parseFloat(x), ny = parseFloat(y);
      var c = (isNaN(nx) || isNaN(ny)) ? x.localeCompare(y) : nx - ny;
      return ascending ? c : -c;
    });
    th.setAttribute("data-order", ascending ? "ascending" : "descending");
    rows.forEach(function (r) { body.appendChild(r); });
  });
});
"#;

const STYLE: &str = "body{font-family:sans-serif;margin:2em;max-width:1100px}table{border-collapse:collapse}\
td,th{border:1px solid #ccc;padding:3px 8px;text-align:left}th{background:#eee;cursor:pointer}\
figure{margin:1em 0}figure svg{max-width:100%;height:auto}.warning{color:#a40}";

/// Write `report.html` into `dir` (a run, comparison or suite folder, recognised by its files) through a
/// temporary file; its path.
pub fn write_report(dir: &Path) -> Result<PathBuf> {
    let html = report_html(dir)?;
    let path = dir.join(names::REPORT);
    write_atomic(&path, html.as_bytes())?;
    Ok(path)
}

/// The page for `dir`.
pub fn report_html(dir: &Path) -> Result<String> {
    // The page names what it shows, never the folder: the same run in two folders gives the same page.
    let mut body = String::new();
    let title;
    if dir.join(names::SUITE_CSV).is_file() {
        title = "suite".to_string();
        body.push_str("<h1>Suite: every controller on every arm</h1>");
        body.push_str(&csv_table(&dir.join(names::SUITE_CSV))?);
        let _ = write!(
            body,
            "<p>The wall-clock columns ({}) are in {}: the page holds only what the same suite gives again, bit \
             for bit.</p>",
            names::SUITE_WALL_CLOCK_COLUMNS.join(", "),
            names::SUITE_CSV
        );
        body.push_str(&figure(dir, names::SUITE_SVG, "Learning curves, one panel per arm")?);
        if dir.join(names::TUNE_CSV).is_file() {
            body.push_str("<h2>Every point of every tuning grid</h2>");
            body.push_str(&csv_table(&dir.join(names::TUNE_CSV))?);
        }
    } else if dir.join(names::CONTROLLERS_CSV).is_file() {
        title = "comparison".to_string();
        body.push_str("<h1>Comparison: every controller through the same trials</h1>");
        body.push_str(&csv_table(&dir.join(names::CONTROLLERS_CSV))?);
        body.push_str(&figure(dir, names::COMPARISON_SVG, "Learning curves of every controller")?);
        for controller in subfolders_with_summary(dir)? {
            let _ = write!(body, "<h2>{}</h2>", escape(&controller));
            body.push_str(&run_section(&dir.join(&controller))?);
        }
    } else if dir.join(names::SUMMARY).is_file() {
        title = "run".to_string();
        body.push_str("<h1>Run</h1>");
        body.push_str(&run_section(dir)?);
    } else {
        return Err(input!(Folder;
            "`{}` holds no run, comparison or suite (no {}, {} or {}); give the folder `ilnn run`, `compare` or \
             `suite` wrote",
            dir.display(), names::SUMMARY, names::CONTROLLERS_CSV, names::SUITE_CSV
        ));
    }
    Ok(format!(
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>ilnn: {}</title>\
         <style>{STYLE}</style></head>\n<body>\n{body}\n<script>{SORT_SCRIPT}</script>\n</body></html>\n",
        escape(&title)
    ))
}

/// A run folder's summary, warnings and plots.
fn run_section(dir: &Path) -> Result<String> {
    let text = read(&dir.join(names::SUMMARY))?;
    let summary: serde_json::Value = serde_json::from_str(&text)
        .map_err(|e| input!(Folder; "`{}` is not a summary: {e}", dir.join(names::SUMMARY).display()))?;
    let mut out = String::from("<h3>Summary</h3><table class=\"summary\"><tbody>");
    for (key, label) in SUMMARY_FIELDS {
        if let Some(v) = summary.get(*key).filter(|v| !v.is_null()) {
            let _ = write!(out, "<tr><th>{}</th><td>{}</td></tr>", escape(label), escape(&shown(v)));
        }
    }
    out.push_str("</tbody></table><h3>Warnings</h3>");
    let warnings: Vec<String> =
        summary.get("warnings").and_then(|w| w.as_array()).map(|w| w.iter().map(shown).collect()).unwrap_or_default();
    if warnings.is_empty() {
        out.push_str("<p>none</p>");
    } else {
        out.push_str("<ul>");
        for w in &warnings {
            let _ = write!(out, "<li class=\"warning\">{}</li>", escape(w));
        }
        out.push_str("</ul>");
    }
    for (file, caption) in RUN_PLOTS {
        if dir.join(file).is_file() {
            out.push_str(&figure(dir, file, caption)?);
        }
    }
    Ok(out)
}

/// `file` of `dir` (an SVG) inlined in a captioned figure.
fn figure(dir: &Path, file: &str, caption: &str) -> Result<String> {
    let svg = read(&dir.join(file))?;
    let start = svg.find("<svg").ok_or_else(|| input!(Folder; "`{}` is not an SVG", dir.join(file).display()))?;
    Ok(format!(
        "<figure class=\"plot\" data-file=\"{}\">{}<figcaption>{}</figcaption></figure>",
        escape(file),
        &svg[start..],
        escape(caption)
    ))
}

/// A CSV file as a sortable table, without its wall-clock columns.
fn csv_table(path: &Path) -> Result<String> {
    let bad = |e: csv::Error| input!(Folder; "`{}` is not a table: {e}", path.display());
    let mut reader = csv::Reader::from_path(path).map_err(bad)?;
    let headers = reader.headers().map_err(bad)?.clone();
    let kept: Vec<bool> = headers.iter().map(|h| !names::SUITE_WALL_CLOCK_COLUMNS.contains(&h)).collect();
    let mut out = String::from("<table class=\"sortable\"><thead><tr>");
    for (h, _) in headers.iter().zip(&kept).filter(|(_, k)| **k) {
        let _ = write!(out, "<th>{}</th>", escape(h));
    }
    out.push_str("</tr></thead><tbody>");
    for row in reader.records() {
        out.push_str("<tr>");
        for (cell, _) in row.map_err(bad)?.iter().zip(&kept).filter(|(_, k)| **k) {
            let _ = write!(out, "<td>{}</td>", escape(cell));
        }
        out.push_str("</tr>");
    }
    out.push_str("</tbody></table>");
    Ok(out)
}

/// The subfolders of a comparison that hold a run (one per controller), sorted.
fn subfolders_with_summary(dir: &Path) -> Result<Vec<String>> {
    let entries = std::fs::read_dir(dir).map_err(|e| input!(Folder; "cannot read `{}`: {e}", dir.display()))?;
    let mut names: Vec<String> = entries
        .filter_map(|e| e.ok())
        .filter(|e| e.path().join(names::SUMMARY).is_file())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    Ok(names)
}

fn read(path: &Path) -> Result<String> {
    std::fs::read_to_string(path).map_err(|e| input!(Folder; "cannot read `{}`: {e}", path.display()))
}

/// A summary value as the page shows it: numbers to four significant digits, lists joined.
fn shown(v: &serde_json::Value) -> String {
    match v {
        serde_json::Value::String(s) => s.clone(),
        serde_json::Value::Number(n) if n.is_f64() => format!("{:.4e}", n.as_f64().unwrap_or(f64::NAN)),
        serde_json::Value::Array(a) => a.iter().map(shown).collect::<Vec<_>>().join(", "),
        serde_json::Value::Object(o) => {
            o.iter().map(|(k, v)| format!("{k}: {}", shown(v))).collect::<Vec<_>>().join(", ")
        }
        other => other.to_string(),
    }
}

/// `s` with HTML's special characters escaped.
fn escape(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_folder_that_holds_nothing_is_refused_by_name_and_text_is_escaped() {
        let dir = tempfile::tempdir().unwrap();
        let e = report_html(dir.path()).unwrap_err().to_string();
        assert!(e.contains("holds no run, comparison or suite"), "{e}");
        assert_eq!(escape("a<b & \"c\">"), "a&lt;b &amp; &quot;c&quot;&gt;");
        assert_eq!(shown(&serde_json::json!(0.000123456)), "1.2346e-4");
        assert_eq!(shown(&serde_json::json!(["a", "b"])), "a, b");
    }
}
