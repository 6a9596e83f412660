//! `report.html`: written into every run folder and a comparison's, self-contained (every plot inlined, no
//! reference outside the page), the same page for the same run in two folders, and `write_report` again
//! gives the same bytes. (The page in a real browser: scripts/report_check.sh, run by `make test`.)

use ilnn_experiment::{ControllerKind, Experiment, Silent, run_folder, write_report};

fn experiment() -> Experiment {
    Experiment::from_file("../../examples/analytic_two_link.toml").unwrap().with_trials(4)
}

#[test]
fn a_run_folders_report_inlines_its_summary_warnings_and_every_plot() {
    let dir = tempfile::tempdir().unwrap();
    let (a, b) = (dir.path().join("a"), dir.path().join("b"));
    let outcome = experiment().run_saving(&a, false, &mut Silent).unwrap();
    experiment().run_saving(&b, false, &mut Silent).unwrap();
    let page = std::fs::read_to_string(a.join(run_folder::REPORT)).unwrap();
    assert_eq!(page, std::fs::read_to_string(b.join(run_folder::REPORT)).unwrap(), "the folder is not in the page");
    for plot in [run_folder::LEARNING_CURVE, run_folder::TRACKING_PLOT, run_folder::ERROR_PLOT, run_folder::TORQUE_PLOT]
    {
        assert!(a.join(plot).is_file());
        let at = page.find(&format!("data-file=\"{plot}\"")).unwrap_or_else(|| panic!("{plot} is not in the page"));
        assert!(page[at..].trim_start_matches(|c| c != '>').starts_with("><svg"), "{plot} is not inlined");
    }
    let final_error = format!("{:.4e}", outcome.final_error().unwrap());
    assert!(page.contains(&format!("<th>final max error</th><td>{final_error}</td>")), "{final_error}");
    assert!(page.contains("<h3>Warnings</h3>"));
    assert!(!page.contains("src=\"http") && !page.contains("href=\"http"), "nothing outside the page");
    // Written again from the folder: the same bytes.
    std::fs::remove_file(a.join(run_folder::REPORT)).unwrap();
    write_report(&a).unwrap();
    assert_eq!(std::fs::read_to_string(a.join(run_folder::REPORT)).unwrap(), page);
}

#[test]
fn a_comparisons_report_has_its_sortable_table_and_each_controllers_run() {
    let dir = tempfile::tempdir().unwrap();
    let cmp = experiment().compare(&[ControllerKind::ILNN, ControllerKind::PD], &mut Silent).unwrap();
    let out = cmp.write(&dir.path().join("cmp"), false).unwrap();
    let page = std::fs::read_to_string(out.join(run_folder::REPORT)).unwrap();
    assert!(page.contains("<table class=\"sortable\">") && page.contains("data-file=\"comparison.svg\""));
    assert!(page.contains("<h2>ilnn</h2>") && page.contains("<h2>pd</h2>"));
    assert_eq!(page.matches("data-file=\"learning_curve.svg\"").count(), 2);
    let e = write_report(dir.path()).unwrap_err().to_string();
    assert!(e.contains("holds no run, comparison or suite"), "{e}");
}
