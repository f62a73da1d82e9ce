//! Output files of the CLI: `trials.csv`, `steps.jsonl`, `manifest.json`, `summary.csv`.

pub mod fit_files;
pub mod provenance;
pub mod run_files;
pub mod steps_jsonl;
pub mod summary_csv;
pub mod trials_csv;
