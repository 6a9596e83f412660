//! The experiment file: its typed sections (`file`, `baselines_config`), the keys a file gives
//! (`given`, `toml_keys`, `table_edits` for `--set`), the input errors' wording (`input_detail`,
//! `plain_terms`), and the loaded, checked experiment ([`LoadedExperiment`](loaded::LoadedExperiment)).

pub mod baselines_config;
pub mod file;
pub mod given;
pub mod input_detail;
pub mod loaded;
pub mod plain_terms;
pub mod table_edits;
pub mod toml_keys;
