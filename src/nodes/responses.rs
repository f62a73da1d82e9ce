//! `responses.csv` (issue 10): one row per move a person made in a recorded trial, appended and
//! synced as it is made, with when the state was shown, when the key came and the reaction
//! time. README's "Run a study" has the data dictionary. Wall-clock times are read here, at the
//! edge; the seat's machine has no clock.

use crate::error::NodeError;
use crate::maze::Move;
use crate::output::run_files::AppendFile;
use crate::protocol::{Phase, SeatView, StepKey};
use std::path::Path;
use std::time::{Instant, SystemTime, UNIX_EPOCH};

/// The header of `responses.csv`.
pub const RESPONSES_HEADER: &str =
    "run,trial,step,seat,move,cell,partner_cell,partner_last_move,shown_unix_ms,key_unix_ms,rt_ms,server_rt_ms,input\n";

/// Where a move came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Input {
    /// A key or button in the page.
    Page,
    /// A ROS teleop message.
    Teleop,
}

/// The moment a step was shown: monotonic (for the reaction time) and wall clock (for the row).
#[derive(Debug, Clone, Copy)]
struct Shown {
    key: StepKey,
    at: Instant,
    unix_ms: u128,
}

/// The responses file of a session, and the step on show.
pub struct Responses {
    file: AppendFile,
    shown: Option<Shown>,
}

fn unix_ms(at: SystemTime) -> u128 {
    at.duration_since(UNIX_EPOCH).map(|d| d.as_millis()).unwrap_or_default()
}

impl Responses {
    /// Creates `path` with its header; an existing file is an error (nothing is overwritten).
    pub fn create(path: &Path) -> Result<Self, NodeError> {
        let dir = path.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."));
        let name = path
            .file_name()
            .and_then(|n| n.to_str())
            .ok_or_else(|| NodeError::Setup(format!("-p responses:={}: expected a file name", path.display())))?;
        let file = AppendFile::create(dir, name, RESPONSES_HEADER)
            .map_err(|e| NodeError::Setup(format!("-p responses:={}: {e}", path.display())))?;
        Ok(Self { file, shown: None })
    }

    /// The page is sent `view`: a step that asks for a move is shown from now.
    pub fn showing(&mut self, view: &SeatView) {
        let asking = view.state.as_ref().filter(|_| view.phase == Phase::YourMove).map(|s| s.key);
        if let Some(key) = asking {
            if self.shown.is_none_or(|s| s.key != key) {
                self.shown = Some(Shown { key, at: Instant::now(), unix_ms: unix_ms(SystemTime::now()) });
            }
        }
    }

    /// The person moved `r#move` for the state in `view` (taken by the seat); `received` is
    /// when the key came in, `page_ms` the page's own time from drawing to the key.
    pub fn moved(
        &mut self,
        view: &SeatView,
        (r#move, input): (Move, Input),
        received: Instant,
        page_ms: Option<f64>,
    ) -> Result<(), NodeError> {
        let Some(state) = &view.state else { return Ok(()) };
        let me = view.seat.index();
        let partner = 1 - me.min(1);
        let cell = |i: usize| state.cells.get(i).map_or(String::new(), |c| c.number().to_string());
        let partner_last = state.last_moves.get(partner).copied().flatten().map_or("", Move::name);
        let shown = self.shown.filter(|s| s.key == state.key);
        let key_unix_ms =
            unix_ms(SystemTime::now()).saturating_sub(Instant::now().saturating_duration_since(received).as_millis());
        let server_rt = shown
            .map_or(String::new(), |s| format!("{:.1}", received.saturating_duration_since(s.at).as_secs_f64() * 1e3));
        let line = format!(
            "{},{},{},{},{},{},{},{},{},{},{},{},{}\n",
            state.key.trial.run,
            state.key.trial.trial,
            state.key.step,
            view.seat,
            r#move.name(),
            cell(me),
            cell(partner),
            partner_last,
            shown.map_or(String::new(), |s| s.unix_ms.to_string()),
            key_unix_ms,
            page_ms.map_or(String::new(), |ms| format!("{ms:.1}")),
            server_rt,
            match input {
                Input::Page => "page",
                Input::Teleop => "teleop",
            },
        );
        self.file.append(&line).map_err(|e| NodeError::Io(e.to_string()))
    }
}
