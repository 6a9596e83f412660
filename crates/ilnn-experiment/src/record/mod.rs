//! The run folder's formats, read and written: its file names (`run_folder`), the checkpoint, the trial
//! journal, `summary.json`, traces, learning curves and plots, and the output folder itself (`out_dir`,
//! `folder_lock`), the folder's one-page `report`, with the sink that saves a run as it goes (`saving`), what the safeguard leaves
//! (`safeguard_record`) and the warning of limits reached (`limits_record`).

pub mod checkpoint;
pub mod curve;
pub mod folder_lock;
pub mod journal;
pub mod limits_record;
pub mod out_dir;
pub mod plot;
pub mod report;
pub mod run_folder;
pub mod safeguard_record;
pub mod saving;
pub mod summary;
pub mod trace_csv;
pub mod tracked;
