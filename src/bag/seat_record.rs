//! One seat's view of a recorded session, for a fit (`fit::SeatRecord`): the world's states
//! and outcomes checked at the wire boundary as a live seat checks them, and the seat's
//! executed moves as `SeatScript` reads them (the recorded world's account wins).

use super::read::RawMessage;
use super::seat_script::SeatScript;
use crate::fit::RecordedTrial;
use crate::interface::boundary::Session;
use crate::interface::topics::{Topic, TopicIndex};
use crate::interface::{decode, TrialOutcome, WorldState};
use crate::maze::Seat;
use crate::protocol::{StepState, TrialEnd, TrialKey};
use std::collections::BTreeMap;

/// `seat`'s trials among `messages` (those with an outcome), checked against the recorded
/// `session`; `fit::SeatRecord::new` makes a record of them, or of those of several bags
/// (the attempts of a resumed session). Messages that do not decode or pass the boundary are
/// left out (a bag's `analyze` counts them); of several states of one step or outcomes of one
/// trial the first counts.
pub fn seat_trials(messages: &[RawMessage], seat: Seat, session: &Session<'_>) -> Vec<RecordedTrial> {
    let mut topics = TopicIndex::new(session.seats());
    let mut states: BTreeMap<TrialKey, BTreeMap<u32, StepState>> = BTreeMap::new();
    let mut ends: BTreeMap<TrialKey, TrialEnd> = BTreeMap::new();
    for m in messages {
        match topics.get(m.topic()) {
            Some(Topic::State) => {
                if let Some(s) =
                    decode::<WorldState>(&m.data).ok().and_then(|w| StepState::try_from((&w, session)).ok())
                {
                    states.entry(s.key.trial).or_default().entry(s.key.step).or_insert(s);
                }
            }
            Some(Topic::Outcome) => {
                if let Some(e) =
                    decode::<TrialOutcome>(&m.data).ok().and_then(|w| TrialEnd::try_from((&w, session)).ok())
                {
                    ends.entry(e.key).or_insert(e);
                }
            }
            _ => {}
        }
    }
    let script = SeatScript::from_messages(messages, seat, session);
    ends.into_iter()
        .map(|(key, end)| {
            // The states the trial showed: its steps, and the one nobody finished (a timeout).
            let shown: Vec<StepState> = states
                .remove(&key)
                .unwrap_or_default()
                .into_values()
                .filter(|s| s.key.step as usize <= end.steps + 1)
                .collect();
            let moves = shown
                .iter()
                .filter_map(|s| match script.answer(s) {
                    (action, true) => Some((s.key.step, action.r#move)),
                    _ => None,
                })
                .collect();
            RecordedTrial { key, states: shown, end, moves }
        })
        .collect()
}
